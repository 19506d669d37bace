# Corner rounding. A 3 m row of 0.9 m tall cabinets stands out from the south wall across the
# straight line from the start to the goal. From the start the camera (0.45 m up) sees only the
# row's long west face: the north end face and the whole east (far) face have never been seen,
# and neither has a crate tucked in right behind the end nor the waste bin further along the
# back. The only way to the goal rounds the north end; a path that hugs the corner drives into
# the hidden crate, and one that cuts back along the far face meets the bin.
name: long_wall
description: 3 m cabinet row seen from one side; goal behind it, hidden crate right behind the far end
size_m: [8.0, 6.0]
ceiling_height_m: 2.6
seed: 31
start: {x: 1.2, y: 1.2, yaw_deg: 0}
goals:
  behind: [4.6, 1.2]         # map (3.4, 0.0): straight ahead, on the far side of the row
  behind_far: [5.8, 0.7]     # map (4.6, -0.5): further along the back, past the bin
  round_end: [4.4, 3.7]      # map (3.2, 2.5): just round the end, beside the crate
walls:
  - {name: south, points: [[0, 0], [8, 0]], height_m: 2.6, texture: poster}
  - {name: east, points: [[8, 0], [8, 6]], height_m: 2.6, texture: paint}
  - {name: north, points: [[8, 6], [0, 6]], height_m: 2.6, texture: concrete}
  - {name: west, points: [[0, 6], [0, 0]], height_m: 2.6, texture: paint}
boxes:
  # The cabinet row: x 3.0..3.5, y 0..3.0 (touches the south wall, so only the north end is open).
  - {name: cabinets_1, centre: [3.25, 0.5], size: [0.5, 1.0], height_m: 0.9, texture: cabinet}
  - {name: cabinets_2, centre: [3.25, 1.5], size: [0.5, 1.0], height_m: 0.9, texture: cabinet}
  - {name: cabinets_3, centre: [3.25, 2.5], size: [0.5, 1.0], height_m: 0.9, texture: cabinet}
  - {name: printer, centre: [3.25, 2.6], size: [0.45, 0.5], height_m: 0.3, z_min_m: 0.9, texture: metal}
  # Tucked in right behind the north end on the far side, lower than the cabinets: x 3.6..4.1,
  # y 2.52..3.12, so it sticks out 0.12 m past the row's end (still hidden from the start).
  - {name: crate_hidden, centre: [3.85, 2.82], size: [0.5, 0.6], height_m: 0.5, texture: wood}
  - {name: desk_n, centre: [5.5, 5.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: shelf_e, centre: [7.75, 2.5], size: [0.5, 1.4], height_m: 1.8, texture: cabinet}
  - {name: crate_w, centre: [0.5, 4.8], size: [0.6, 0.6], height_m: 0.5, yaw_deg: 20, texture: poster}
cylinders:
  - {name: bin_back, centre: [3.78, 1.55], radius_m: 0.17, height_m: 0.55, texture: metal}
  - {name: stool, centre: [5.6, 4.6], radius_m: 0.17, height_m: 0.45, texture: fabric}
