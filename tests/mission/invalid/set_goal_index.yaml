# expect: 8:7: skill set_goal: index 2 is out of range: there are 2 waypoints, so 0..1
mission:
  name: set_goal_index
parameters:
  waypoints: [{x: 1.0, y: 0.0}, {x: 2.0, y: 0.0}]
tree:
  sequence:
    - set_goal: {waypoints: $waypoints, index: 2}
    - plan
