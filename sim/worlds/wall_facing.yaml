# Close to plain surfaces. The robot starts 0.8 m in front of a large plain box (1.4 m tall,
# 2.0 m wide, painted), so the first thing it sees is an untextured face with only a thin strip
# of floor below it, and it has to turn away close to it and drive along it. The goal `alcove` is
# at the back of a narrow (0.8 m wide, 1.1 m deep) painted alcove in the east wall, 0.3 m from the
# back and 0.4 m from either side, so the last metre is driven within ~0.5 m of plain walls: the
# back wall fills the view at 0.4-0.6 m, at the D455's 0.4 m minimum range, and offers visual
# tracking little texture. `corner` is right beside the room's south-east corner (0.45 m from
# both walls); `box_back` is tucked 0.35 m behind the plain box.
name: wall_facing
description: start 0.8 m from a plain box face, goal at the back of a narrow plain alcove
size_m: [7.2, 5.0]
ceiling_height_m: 2.5
seed: 79
start: {x: 1.0, y: 2.5, yaw_deg: 0}
goals:
  alcove: [6.8, 2.5]        # map (5.8, 0.0): 0.3 m from the alcove's back, 0.4 m from its sides
  corner: [5.55, 0.45]      # map (4.55, -2.05): beside the south-east corner
  box_back: [2.75, 2.5]     # map (1.75, 0.0): right behind the plain box (0.35 m from its back face)
walls:
  # Outer walls with the alcove (x 6.0 .. 7.1, y 2.1 .. 2.9) let into the east wall.
  - {name: south, points: [[0, 0], [6.0, 0]], height_m: 2.5, texture: paint}
  - {name: east_s, points: [[6.0, 0], [6.0, 2.1]], height_m: 2.5, texture: paint}
  - {name: alcove, points: [[6.0, 2.1], [7.1, 2.1], [7.1, 2.9], [6.0, 2.9]], height_m: 2.5, texture: paint}
  - {name: east_n, points: [[6.0, 2.9], [6.0, 5.0]], height_m: 2.5, texture: paint}
  - {name: north, points: [[6.0, 5.0], [0, 5.0]], height_m: 2.5, texture: concrete}
  - {name: west, points: [[0, 5.0], [0, 0]], height_m: 2.5, texture: poster}
boxes:
  # The plain box the robot starts facing: x 1.8 .. 2.4, y 1.5 .. 3.5.
  - {name: plain_box, centre: [2.1, 2.5], size: [0.6, 2.0], height_m: 1.4, texture: paint}
  - {name: desk_n, centre: [3.5, 4.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: cabinet_w, centre: [0.3, 0.9], size: [0.55, 1.2], height_m: 1.8, texture: cabinet}
cylinders:
  - {name: bin, centre: [4.8, 4.4], radius_m: 0.18, height_m: 0.5, texture: metal}
