# expect: 5:3: parameter 'goal' has no default
mission:
  name: parameter_without_default
parameters:
  goal: {type: point2}
tree: {plan: {goal: $goal}}
