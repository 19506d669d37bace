# A cluttered 7 x 6 m room: tables and chairs whose legs are 3-4 cm thin cylinders that
# only show up in the map after a few frames (the thesis' thin and small objects).
name: cluttered
description: 7 x 6 m room with tables, chairs on thin legs and stools
size_m: [7.0, 6.0]
ceiling_height_m: 2.6
seed: 17
start: {x: 0.8, y: 3.0, yaw_deg: 0}
goals:
  far_corner: [6.2, 5.2]
  between_tables: [3.6, 3.0]
  south_east: [6.2, 0.8]
walls:
  - {name: outer, points: [[0, 0], [7, 0], [7, 6], [0, 6], [0, 0]], height_m: 2.6, texture: paint}
boxes:
  - {name: table_a_top, centre: [3.6, 1.3], size: [1.4, 0.8], height_m: 0.04, z_min_m: 0.72, texture: wood}
  - {name: table_b_top, centre: [3.6, 4.7], size: [1.4, 0.8], height_m: 0.04, z_min_m: 0.72, texture: wood}
  - {name: chair_1_seat, centre: [2.6, 1.9], size: [0.42, 0.42], height_m: 0.04, z_min_m: 0.43, yaw_deg: 0, texture: fabric}
  - {name: chair_1_back, centre: [2.600, 2.090], size: [0.42, 0.03], height_m: 0.4, z_min_m: 0.47, yaw_deg: 0, texture: fabric}
  - {name: chair_2_seat, centre: [4.6, 1.9], size: [0.42, 0.42], height_m: 0.04, z_min_m: 0.43, yaw_deg: 0, texture: fabric}
  - {name: chair_2_back, centre: [4.600, 2.090], size: [0.42, 0.03], height_m: 0.4, z_min_m: 0.47, yaw_deg: 0, texture: fabric}
  - {name: chair_3_seat, centre: [2.6, 4.1], size: [0.42, 0.42], height_m: 0.04, z_min_m: 0.43, yaw_deg: 180, texture: fabric}
  - {name: chair_3_back, centre: [2.600, 3.910], size: [0.42, 0.03], height_m: 0.4, z_min_m: 0.47, yaw_deg: 180, texture: fabric}
  - {name: chair_4_seat, centre: [4.6, 4.1], size: [0.42, 0.42], height_m: 0.04, z_min_m: 0.43, yaw_deg: 180, texture: fabric}
  - {name: chair_4_back, centre: [4.600, 3.910], size: [0.42, 0.03], height_m: 0.4, z_min_m: 0.47, yaw_deg: 180, texture: fabric}
  - {name: chair_5_seat, centre: [5.6, 3.0], size: [0.42, 0.42], height_m: 0.04, z_min_m: 0.43, yaw_deg: 90, texture: fabric}
  - {name: chair_5_back, centre: [5.410, 3.000], size: [0.42, 0.03], height_m: 0.4, z_min_m: 0.47, yaw_deg: 90, texture: fabric}
  - {name: chair_6_seat, centre: [1.8, 3.6], size: [0.42, 0.42], height_m: 0.04, z_min_m: 0.43, yaw_deg: 30, texture: fabric}
  - {name: chair_6_back, centre: [1.705, 3.765], size: [0.42, 0.03], height_m: 0.4, z_min_m: 0.47, yaw_deg: 30, texture: fabric}
  - {name: shelf, centre: [6.75, 3.0], size: [0.4, 1.6], height_m: 1.8, texture: cabinet}
cylinders:
  - {name: table_a_leg0, centre: [2.95, 0.95], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: table_a_leg1, centre: [4.25, 0.95], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: table_a_leg2, centre: [4.25, 1.65], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: table_a_leg3, centre: [2.95, 1.65], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: table_b_leg0, centre: [2.95, 4.35], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: table_b_leg1, centre: [4.25, 4.35], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: table_b_leg2, centre: [4.25, 5.05], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: table_b_leg3, centre: [2.95, 5.05], radius_m: 0.02, height_m: 0.72, texture: metal}
  - {name: chair_1_leg0, centre: [2.420, 1.720], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_1_leg1, centre: [2.780, 1.720], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_1_leg2, centre: [2.780, 2.080], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_1_leg3, centre: [2.420, 2.080], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_2_leg0, centre: [4.420, 1.720], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_2_leg1, centre: [4.780, 1.720], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_2_leg2, centre: [4.780, 2.080], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_2_leg3, centre: [4.420, 2.080], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_3_leg0, centre: [2.780, 4.280], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_3_leg1, centre: [2.420, 4.280], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_3_leg2, centre: [2.420, 3.920], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_3_leg3, centre: [2.780, 3.920], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_4_leg0, centre: [4.780, 4.280], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_4_leg1, centre: [4.420, 4.280], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_4_leg2, centre: [4.420, 3.920], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_4_leg3, centre: [4.780, 3.920], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_5_leg0, centre: [5.780, 2.820], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_5_leg1, centre: [5.780, 3.180], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_5_leg2, centre: [5.420, 3.180], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_5_leg3, centre: [5.420, 2.820], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_6_leg0, centre: [1.734, 3.354], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_6_leg1, centre: [2.046, 3.534], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_6_leg2, centre: [1.866, 3.846], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: chair_6_leg3, centre: [1.554, 3.666], radius_m: 0.017, height_m: 0.43, texture: metal}
  - {name: stool_0_leg, centre: [5.8, 1.0], radius_m: 0.02, height_m: 0.6, texture: metal}
  - {name: stool_0_seat, centre: [5.8, 1.0], radius_m: 0.16, height_m: 0.04, z_min_m: 0.6, texture: fabric}
  - {name: stool_1_leg, centre: [1.5, 5.2], radius_m: 0.02, height_m: 0.6, texture: metal}
  - {name: stool_1_seat, centre: [1.5, 5.2], radius_m: 0.16, height_m: 0.04, z_min_m: 0.6, texture: fabric}
