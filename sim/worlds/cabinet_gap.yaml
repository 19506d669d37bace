# Office: two rows of 1.8 m tall cabinets wall to wall split the room, with a single 0.8 m gap
# between them (the robot is 0.32 m wide). Right after the gap the goal lies 1.5 m further on and
# 1.5 m to the right, hidden behind another tall cabinet: the robot must thread the gap and turn
# right at once, down the 1.05 m passage between the back of the south row and that cabinet, or
# round the cabinet's far side. Nothing past the gap is visible from the start. A waste bin stands
# right behind the south row's end, hidden by the cabinets until the robot is through the gap: it
# leaves a slot of only 0.49 m to the hiding cabinet, so a robot that turns right at once, cutting
# the corner into the passage, passes the bin with almost no margin; one that keeps clear of the
# unseen back of the row goes round the hiding cabinet's far side.
name: cabinet_gap
description: office with a 0.8 m gap between 1.8 m cabinets, goal behind another cabinet right after it
size_m: [8.0, 7.0]
ceiling_height_m: 2.7
seed: 53
start: {x: 1.0, y: 3.5, yaw_deg: 0}
goals:
  past_gap: [5.0, 2.0]      # map (4.0, -1.5): 1.5 m past the gap, 1.5 m right, behind the cabinet
  through: [5.0, 3.5]       # map (4.0, 0.0): straight through the gap
  gap: [3.25, 3.5]          # map (2.25, 0.0): in the gap itself
walls:
  - {name: south, points: [[0, 0], [8, 0]], height_m: 2.7, texture: poster}
  - {name: east, points: [[8, 0], [8, 7]], height_m: 2.7, texture: paint}
  - {name: north, points: [[8, 7], [0, 7]], height_m: 2.7, texture: concrete}
  - {name: west, points: [[0, 7], [0, 0]], height_m: 2.7, texture: paint}
boxes:
  # South row x 3.0..3.5, y 0..3.1; north row y 3.9..7.0: the gap is y 3.1..3.9.
  - {name: cabinets_s1, centre: [3.25, 0.775], size: [0.5, 1.55], height_m: 1.8, texture: cabinet}
  - {name: cabinets_s2, centre: [3.25, 2.325], size: [0.5, 1.55], height_m: 1.8, texture: cabinet}
  - {name: cabinets_n1, centre: [3.25, 4.675], size: [0.5, 1.55], height_m: 1.8, texture: cabinet}
  - {name: cabinets_n2, centre: [3.25, 6.225], size: [0.5, 1.55], height_m: 1.8, texture: cabinet}
  # The cabinet hiding the goal: x 4.555..5.155, y 2.3..3.0 (1.055 m passage to the south row's back).
  - {name: cabinet_hide, centre: [4.855, 2.65], size: [0.6, 0.7], height_m: 1.8, texture: cabinet}
  - {name: desk_w1, centre: [0.9, 0.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_w2, centre: [0.9, 6.6], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_e1, centre: [6.6, 0.4], size: [1.6, 0.8], height_m: 0.75, texture: wood}
  - {name: desk_e2, centre: [7.6, 4.5], size: [0.8, 1.6], height_m: 0.75, texture: wood}
  - {name: monitor_e2, centre: [7.8, 4.5], size: [0.06, 0.6], height_m: 0.4, z_min_m: 0.75, texture: metal}
cylinders:
  - {name: chair_w1, centre: [1.2, 1.2], radius_m: 0.25, height_m: 0.5, texture: fabric}
  - {name: chair_e1, centre: [6.7, 1.3], radius_m: 0.25, height_m: 0.5, texture: fabric}
  - {name: chair_e2, centre: [6.8, 4.3], radius_m: 0.25, height_m: 0.5, texture: fabric}
  - {name: bin, centre: [7.0, 2.6], radius_m: 0.18, height_m: 0.5, texture: metal}
  # A waste bin right behind the south row's end (x 3.705 .. 4.065), hidden by the cabinets until
  # the robot is through the gap: it narrows the passage to 0.49 m, and a corner-cutting turn right
  # after the gap runs into it.
  - {name: bin_hidden, centre: [3.885, 2.8], radius_m: 0.18, height_m: 0.5, texture: metal}
shiny:
  - {name: whiteboard, from: [0.0, 4.6], to: [0.0, 2.4], z_min_m: 0.9, z_max_m: 2.0, invalid_fraction: 0.5}
