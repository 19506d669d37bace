# set: max_speed_mps=0.5
# expect: <--set #1>:1:1: --set max_speed_mps=0.5: 0.5 m/s is above the maximum 0.25 m/s
mission:
  name: bad_override
parameters:
  max_speed_mps: {type: float, default: 0.2, min: 0.0, max: 0.25}
tree:
  follow_carrot: {max_speed_mps: $max_speed_mps}
