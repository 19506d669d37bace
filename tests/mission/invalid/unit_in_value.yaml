# expect: 5:34: skill follow_carrot parameter 'max_speed_mps': expected a number in m/s, got string '0.2 m/s'; write the number alone
mission:
  name: unit_in_value
tree:
  follow_carrot: {max_speed_mps: 0.2 m/s}
