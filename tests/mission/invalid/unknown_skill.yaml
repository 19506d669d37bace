# expect: 8:7: unknown node kind 'folow_carrot'
# suggest: follow_carrot
mission:
  name: unknown_skill
tree:
  sequence:
    - plan
    - folow_carrot: {max_speed_mps: 0.2}
