# The thesis' lab-like room: about 8 x 6 m with desks along the walls, a desk island in the
# middle, two tall cabinets and a shiny whiteboard on the far wall (which returned stray depth).
name: lab
description: 8 x 6 m lab with desks, cabinets and a shiny whiteboard
size_m: [8.0, 6.0]
ceiling_height_m: 2.7
seed: 7
start: {x: 1.0, y: 3.0, yaw_deg: 0}
goals:
  whiteboard: [7.2, 3.0]
  window_desk: [6.4, 4.6]
  cabinet_corner: [6.8, 1.6]
  back: [1.0, 1.4]
walls:
  - {name: south, points: [[0, 0], [8, 0]], height_m: 2.7, texture: poster}
  - {name: east, points: [[8, 0], [8, 6]], height_m: 2.7, texture: paint}
  - {name: north, points: [[8, 6], [0, 6]], height_m: 2.7, texture: concrete}
  - {name: west, points: [[0, 6], [0, 0]], height_m: 2.7, texture: paint}
boxes:
  - {name: desk_s1, centre: [2.4, 0.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_s2, centre: [4.4, 0.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_n1, centre: [3.0, 5.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_n2, centre: [5.0, 5.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: island, centre: [4.4, 3.0], size: [1.4, 0.9], height_m: 0.75, texture: wood}
  - {name: monitor, centre: [4.6, 3.0], size: [0.06, 0.6], height_m: 0.4, z_min_m: 0.75, texture: metal}
  - {name: cabinet_se, centre: [7.7, 0.7], size: [0.55, 1.2], height_m: 1.9, texture: cabinet}
  - {name: cabinet_nw, centre: [0.3, 5.2], size: [0.55, 1.2], height_m: 1.8, texture: cabinet}
  - {name: crate, centre: [6.2, 2.0], size: [0.5, 0.5], height_m: 0.45, yaw_deg: 25, texture: poster}
cylinders:
  - {name: bin, centre: [7.4, 5.3], radius_m: 0.18, height_m: 0.5, texture: metal}
  - {name: stool_1, centre: [3.2, 1.3], radius_m: 0.17, height_m: 0.45, texture: fabric}
  - {name: stool_2, centre: [5.2, 4.8], radius_m: 0.17, height_m: 0.45, texture: fabric}
shiny:
  - {name: whiteboard, from: [8.0, 2.0], to: [8.0, 4.0], z_min_m: 0.9, z_max_m: 2.0, invalid_fraction: 0.6}
