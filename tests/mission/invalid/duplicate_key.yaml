# expect: 8:5: duplicate key 'max_speed_mps' (first given at line 7)
mission:
  name: duplicate_key
tree:
  follow_carrot:
    lookahead_m: 0.5
    max_speed_mps: 0.2
    max_speed_mps: 0.25
