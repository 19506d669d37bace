# Deep U-shaped dead end. Three 1.2 m tall partition panels form a U, 4.0 m deep with a 1.2 m
# wide mouth 1 m in front of the start, right on the straight line to the goal. The straight
# route enters the U; the goal is only reachable round the outside (north or south of the U).
# The back panel is 5 m from the start, beyond the 3.5 m the mapping marks obstacles at, so from
# the start the U looks open-ended; the dead end shows only once the robot is inside it. Getting
# out is a hairpin round a panel end (posts mark the ends). Just round each end a 0.29 m deep box
# stands against the outside of the panel (x 2.43 .. 2.93), hidden by the panels from the start
# and from inside the U, and 0.565 m beyond it a waste bin: a robot that comes out of the hairpin
# hugging the panel and cutting the corner brushes the box; one that keeps clear of the unseen
# side of the panel and looks before it drives goes round wide.
name: u_dead_end
description: 4.0 m deep U (1.2 m mouth) right in front of the start; the way round is outside it, past boxes hidden behind the panels
size_m: [10.0, 8.0]
ceiling_height_m: 2.6
seed: 41
start: {x: 1.0, y: 4.0, yaw_deg: 0}
goals:
  beyond: [8.0, 4.0]        # map (7.0, 0.0): straight ahead, behind the U's back panel
  beyond_side: [7.5, 2.6]   # map (6.5, -1.4): behind the U, slightly south
  mouth: [4.0, 4.0]         # map (3.0, 0.0): inside the U (reachable, a dead end)
walls:
  - {name: outer, points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]], height_m: 2.6, texture: paint}
  # The U: mouth at x = 2.0, back at x = 6.0, inside y 3.4 .. 4.6.
  - {name: u_south, points: [[2.0, 3.4], [6.0, 3.4]], height_m: 1.2, texture: fabric}
  - {name: u_back, points: [[6.0, 3.4], [6.0, 4.6]], height_m: 1.2, texture: paint}
  - {name: u_north, points: [[6.0, 4.6], [2.0, 4.6]], height_m: 1.2, texture: fabric}
boxes:
  # Boxes against the outside of both panels just round the mouth (x 2.43 .. 2.93, 0.29 m deep),
  # hidden by the panels from the start and from inside the U.
  - {name: box_s, centre: [2.68, 3.255], size: [0.5, 0.29], height_m: 0.4, texture: poster}
  - {name: box_n, centre: [2.68, 4.745], size: [0.5, 0.29], height_m: 0.4, texture: poster}
  - {name: desk_s, centre: [4.5, 0.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_n, centre: [6.5, 7.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: cabinet_e, centre: [9.7, 5.5], size: [0.5, 1.2], height_m: 1.8, texture: cabinet}
  - {name: crate, centre: [8.0, 1.2], size: [0.5, 0.5], height_m: 0.45, yaw_deg: 30, texture: poster}
cylinders:
  # Posts at the panel ends of the mouth.
  - {name: post_s, centre: [2.0, 3.4], radius_m: 0.04, height_m: 1.25, texture: metal}
  - {name: post_n, centre: [2.0, 4.6], radius_m: 0.04, height_m: 1.25, texture: metal}
  # Waste bins 0.565 m beyond the boxes (surface to surface): between box and bin a slot only a
  # little wider than the 0.32 m robot; the open way round is outside the bins.
  - {name: bin_s, centre: [2.75, 2.365], radius_m: 0.18, height_m: 0.5, texture: metal}
  - {name: bin_n, centre: [2.75, 5.635], radius_m: 0.18, height_m: 0.5, texture: metal}
  - {name: bin, centre: [2.0, 6.8], radius_m: 0.18, height_m: 0.5, texture: metal}
  - {name: plant, centre: [8.8, 6.8], radius_m: 0.22, height_m: 0.7, texture: concrete}
