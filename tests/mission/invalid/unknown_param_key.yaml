# expect: 6:19: unknown key 'lookahed_m' in skill follow_carrot
# suggest: lookahead_m
mission:
  name: unknown_param_key
tree:
  follow_carrot: {lookahed_m: 0.5}
