# A goal inside a closed pen: four 0.9 m tall panels make a fully closed 1.6 x 1.6 m enclosure in
# a 10 x 6 m room, its near side 3 m ahead of the start and its north panel 0.1 m from the room's
# north wall (no way round behind it). The camera (0.45 m up, 10 deg down) cannot see over the
# panels, so the inside, the far (north) panel and the stretch of room wall behind the pen stay
# unknown; most of the room's other walls are beyond the 3.5 m the mapping marks obstacles at. The
# goal `inside` is unreachable and the mission should fail saying so, without driving into the
# panels or circling for ever: a planner that routes through unknown cells finds "ways" out of the
# room through unseen walls and back in behind the pen. `behind` (past the pen) and `beside` are
# reachable.
name: closed_pen
description: goal inside a fully closed 1.6 x 1.6 m pen of 0.9 m panels against the north wall, 3 m from the start
size_m: [10.0, 6.0]
ceiling_height_m: 2.6
seed: 67
start: {x: 1.5, y: 5.1, yaw_deg: 0}
goals:
  inside: [5.3, 5.1]        # map (3.8, 0.0): centre of the pen (unreachable)
  behind: [7.3, 5.1]        # map (5.8, 0.0): past the pen
  beside: [5.3, 3.3]        # map (3.8, -1.8): next to the pen's south panel
walls:
  - {name: outer, points: [[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]], height_m: 2.6, texture: paint}
  # The pen: x 4.5..6.1, y 4.3..5.9, fully closed; its north panel 0.1 m from the wall at y = 6.
  - {name: pen, points: [[4.5, 4.3], [6.1, 4.3], [6.1, 5.9], [4.5, 5.9], [4.5, 4.3]], height_m: 0.9, texture: wood}
boxes:
  - {name: desk_s, centre: [2.5, 0.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_e, centre: [9.6, 3.0], size: [0.8, 1.6], height_m: 0.75, texture: wood}
  - {name: cabinet_se, centre: [8.2, 0.3], size: [1.2, 0.55], height_m: 1.9, texture: cabinet}
cylinders:
  - {name: pen_post_sw, centre: [4.5, 4.3], radius_m: 0.04, height_m: 0.95, texture: metal}
  - {name: pen_post_se, centre: [6.1, 4.3], radius_m: 0.04, height_m: 0.95, texture: metal}
  - {name: pen_post_ne, centre: [6.1, 5.9], radius_m: 0.04, height_m: 0.95, texture: metal}
  - {name: pen_post_nw, centre: [4.5, 5.9], radius_m: 0.04, height_m: 0.95, texture: metal}
  - {name: stool, centre: [3.1, 2.8], radius_m: 0.17, height_m: 0.45, texture: fabric}
