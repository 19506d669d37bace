# An empty 6 x 6 m room: the simplest place to check depth, texture and dynamics.
name: empty
description: empty 6 x 6 m room with plain painted walls
size_m: [6.0, 6.0]
ceiling_height_m: 2.6
seed: 1
start: {x: 1.0, y: 3.0, yaw_deg: 0}
goals:
  far_wall: [5.0, 3.0]
  corner: [5.0, 5.0]
walls:
  - name: outer
    points: [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]
    height_m: 2.6
    texture: paint
