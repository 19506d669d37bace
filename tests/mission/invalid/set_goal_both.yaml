# expect: 5:3: skill set_goal: set_goal needs exactly one of 'goal' or 'waypoints' (with 'index')
mission:
  name: set_goal_both
tree:
  set_goal:
    goal: {x: 1.0, y: 0.0}
    waypoints: [{x: 2.0, y: 0.0}]
    index: 0
