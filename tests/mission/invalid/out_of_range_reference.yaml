# expect: 9:38: skill follow_carrot parameter 'max_speed_mps': 0.4 m/s is above the maximum 0.25 m/s ($speed_mps = 0.4)
mission:
  name: out_of_range_reference
parameters:
  speed_mps: 0.4
tree:
  sequence:
    - plan
    - follow_carrot: {max_speed_mps: $speed_mps}
