# set: gaol.x=4.0
# expect: <--set #1>:1:1: --set gaol.x=4.0: the mission has no parameter 'gaol'
# suggest: goal
mission:
  name: unknown_override
parameters:
  goal: {type: point2, default: {x: 1.0, y: 0.0}}
tree:
  plan: {goal: $goal}
