# A large 20 x 20 m hall (the thesis' full grid size) with pillars, crates and shelves.
name: hall
description: 20 x 20 m hall with pillars, crates and shelf rows
size_m: [20.0, 20.0]
ceiling_height_m: 5.0
seed: 31
start: {x: 2.0, y: 10.0, yaw_deg: 0}
goals:
  far_side: [18.0, 10.0]
  north_east: [17.0, 17.0]
  south_east: [17.0, 3.0]
  shelf_aisle: [10.0, 15.5]
walls:
  - {name: south, points: [[0, 0], [20, 0]], height_m: 5.0, texture: concrete}
  - {name: east, points: [[20, 0], [20, 20]], height_m: 5.0, texture: poster}
  - {name: north, points: [[20, 20], [0, 20]], height_m: 5.0, texture: concrete}
  - {name: west, points: [[0, 20], [0, 0]], height_m: 5.0, texture: paint}
cylinders:
  - {name: pillar_1, centre: [6.0, 6.0], radius_m: 0.3, height_m: 5.0, texture: concrete}
  - {name: pillar_2, centre: [14.0, 6.0], radius_m: 0.3, height_m: 5.0, texture: concrete}
  - {name: pillar_3, centre: [6.0, 14.0], radius_m: 0.3, height_m: 5.0, texture: concrete}
  - {name: pillar_4, centre: [14.0, 14.0], radius_m: 0.3, height_m: 5.0, texture: concrete}
  - {name: drum_1, centre: [11.0, 9.0], radius_m: 0.3, height_m: 0.9, texture: metal}
  - {name: drum_2, centre: [11.7, 9.2], radius_m: 0.3, height_m: 0.9, texture: metal}
boxes:
  - {name: shelf_row_1, centre: [10.0, 17.0], size: [8.0, 0.6], height_m: 2.2, texture: cabinet}
  - {name: shelf_row_2, centre: [10.0, 14.0], size: [6.0, 0.6], height_m: 2.2, texture: cabinet}
  - {name: crate_1, centre: [8.0, 9.0], size: [1.0, 1.0], height_m: 0.8, texture: wood}
  - {name: crate_2, centre: [8.2, 10.6], size: [0.8, 0.8], height_m: 0.6, yaw_deg: 20, texture: poster}
  - {name: crate_3, centre: [15.5, 9.5], size: [1.2, 0.8], height_m: 1.0, yaw_deg: -10, texture: wood}
  - {name: pallet_s, centre: [10.0, 4.0], size: [1.2, 1.0], height_m: 0.15, texture: wood}
  - {name: pallet_load, centre: [10.0, 4.0], size: [1.0, 0.8], height_m: 0.9, z_min_m: 0.15, texture: poster}
  - {name: workbench, centre: [17.5, 4.5], size: [2.0, 0.8], height_m: 0.9, texture: metal}
  - {name: cabinet_w, centre: [0.4, 4.0], size: [0.6, 1.6], height_m: 2.0, texture: cabinet}
