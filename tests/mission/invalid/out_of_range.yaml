# expect: 7:23: skill follow_carrot parameter 'max_yaw_rate_dps': 45 deg/s is above the maximum 30 deg/s
mission:
  name: out_of_range
tree:
  follow_carrot:
    max_speed_mps: 0.2
    max_yaw_rate_dps: 45
