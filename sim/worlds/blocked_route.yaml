# Two rooms joined by two gaps in a dividing wall at y = 4. The short route to the goal goes
# through the west gap, but a stack of boxes right behind it closes it off. From the start
# (facing east) the camera cannot see behind the west gap: the blockage only appears once the
# robot turns north towards it, and the robot must come back and go round by the east gap.
name: blocked_route
description: first route (west gap) blocked, visible only after turning towards it
size_m: [10.0, 8.0]
ceiling_height_m: 2.6
seed: 23
start: {x: 1.0, y: 1.0, yaw_deg: 0}
goals:
  north_west: [2.0, 6.5]
  north_east: [8.5, 6.5]
  south_east: [8.5, 1.5]
walls:
  - {name: outer, points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]], height_m: 2.6, texture: paint}
  - {name: divider_w, points: [[0, 4], [1.5, 4]], height_m: 2.6, texture: concrete}
  - {name: divider_mid, points: [[2.5, 4], [8.0, 4]], height_m: 2.6, texture: poster}
  - {name: divider_e, points: [[9.0, 4], [10, 4]], height_m: 2.6, texture: concrete}
boxes:
  - {name: blockage, centre: [2.0, 4.5], size: [2.2, 0.4], height_m: 0.9, texture: cabinet}
  - {name: blockage_top, centre: [1.8, 4.5], size: [0.6, 0.4], height_m: 0.4, z_min_m: 0.9, texture: wood}
  - {name: desk_s, centre: [5.0, 0.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: shelf_e, centre: [9.7, 2.0], size: [0.4, 1.4], height_m: 1.7, texture: cabinet}
  - {name: desk_n, centre: [6.0, 7.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: crate_n, centre: [4.5, 6.0], size: [0.6, 0.6], height_m: 0.5, yaw_deg: 15, texture: poster}
cylinders:
  - {name: bin, centre: [7.0, 2.5], radius_m: 0.2, height_m: 0.55, texture: metal}
