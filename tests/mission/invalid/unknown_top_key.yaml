# expect: 5:1: unknown key 'paramters' in the mission file
# suggest: parameters
mission:
  name: unknown_top_key
paramters:
  goal: {type: point2, default: {x: 1.0, y: 0.0}}
tree: goal_reached
