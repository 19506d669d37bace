# Two goals, one unreachable. A full-height partition closes off the room's north-east corner as
# a store room whose only door is shut (a door leaf filling the 0.9 m doorway). Goal `first` is
# inside that store room, so it cannot be reached; goal `second` is in the main room, reachable.
# For a mission that tries `first`, finds it unreachable and falls back to `second`. The main room
# is 11 x 8 m: most of its outer walls are more than 3.5 m from the start (beyond where the mapping
# marks obstacles), and two tall cabinets against the north and west walls hide stretches of them,
# so a planner that routes through unknown cells keeps finding ways out of the room and round to
# the store room's back; one that closes the seen outline says "no path" and moves on.
name: two_exits
description: goal `first` behind a closed door (unreachable), goal `second` reachable
size_m: [11.0, 8.0]
ceiling_height_m: 2.6
seed: 89
start: {x: 3.0, y: 4.5, yaw_deg: 0}
goals:
  first: [9.8, 7.0]         # map (6.8, 2.5): in the closed store room
  second: [9.8, 3.5]        # map (6.8, -1.0): in the main room
walls:
  - {name: outer, points: [[0, 0], [11, 0], [11, 8], [0, 8], [0, 0]], height_m: 2.6, texture: paint}
  # Store room x 8.5 .. 11, y 6.0 .. 8; doorway x 9.3 .. 10.2 on y = 6.0, closed by the leaf.
  - {name: store_w, points: [[8.5, 8.0], [8.5, 6.0], [9.3, 6.0]], height_m: 2.6, texture: concrete}
  - {name: store_s, points: [[10.2, 6.0], [11.0, 6.0]], height_m: 2.6, texture: concrete}
boxes:
  - {name: door_leaf, centre: [9.75, 6.0], size: [0.9, 0.05], height_m: 2.0, texture: wood}
  - {name: store_shelf, centre: [10.0, 7.7], size: [1.6, 0.5], height_m: 1.8, texture: cabinet}
  - {name: desk_s, centre: [6.0, 2.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_n, centre: [5.0, 7.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: crate, centre: [7.5, 4.5], size: [0.6, 0.6], height_m: 0.5, yaw_deg: 15, texture: poster}
  - {name: cabinet_nw, centre: [2.5, 7.7], size: [1.2, 0.5], height_m: 1.9, texture: cabinet}
  - {name: cabinet_sw, centre: [0.3, 1.5], size: [0.5, 1.2], height_m: 1.9, texture: cabinet}
cylinders:
  - {name: bin, centre: [10.6, 2.4], radius_m: 0.18, height_m: 0.5, texture: metal}
  - {name: stool, centre: [5.2, 3.3], radius_m: 0.17, height_m: 0.45, texture: fabric}
