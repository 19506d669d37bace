# expect: 6:21: unknown parameter type 'flaot'
# suggest: float
mission:
  name: parameter_bad_type
parameters:
  speed_mps: {type: flaot, default: 0.2}
tree: follow_carrot
