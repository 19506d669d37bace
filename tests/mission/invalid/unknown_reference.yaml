# expect: 8:16: unknown reference '$gaol'
# suggest: $goal
mission:
  name: unknown_reference
parameters:
  goal: {type: point2, default: {x: 4.0, y: 0.0}}
tree:
  plan: {goal: $gaol}
