# A 14 m corridor, 2 m wide, with a door (an opening with a half-open door leaf) into a room.
name: corridor
description: 14 x 2 m corridor with a door into a 4 x 4 m room
size_m: [14.0, 6.0]
ceiling_height_m: 2.5
seed: 11
start: {x: 1.0, y: 1.0, yaw_deg: 0}
goals:
  corridor_end: [13.0, 1.0]
  room: [6.6, 3.4]
  door: [6.95, 1.4]
walls:
  - {name: corridor_south, points: [[0, 0], [14, 0]], height_m: 2.5, texture: poster}
  - {name: corridor_end_e, points: [[14, 0], [14, 2]], height_m: 2.5, texture: concrete}
  - {name: corridor_north_e, points: [[14, 2], [7.4, 2]], height_m: 2.5, texture: paint}
  - {name: room, points: [[7.4, 2], [9, 2], [9, 6], [5, 6], [5, 2], [6.5, 2]], height_m: 2.5, texture: concrete}
  - {name: corridor_north_w, points: [[6.5, 2], [0, 2], [0, 0]], height_m: 2.5, texture: paint}
boxes:
  - {name: door_leaf, centre: [7.38, 2.47], size: [0.04, 0.9], height_m: 2.0, texture: wood}
  - {name: bench, centre: [3.5, 0.25], size: [1.2, 0.4], height_m: 0.45, texture: wood}
  - {name: room_table, centre: [7.5, 4.8], size: [1.0, 0.8], height_m: 0.75, texture: wood}
  - {name: room_shelf, centre: [5.3, 4.0], size: [0.4, 1.5], height_m: 1.6, texture: cabinet}
cylinders:
  - {name: plant_pot, centre: [10.5, 1.7], radius_m: 0.2, height_m: 0.6, texture: concrete}
