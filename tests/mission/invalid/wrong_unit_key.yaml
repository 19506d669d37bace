# expect: 6:19: wrong unit: 'max_speed_kmh' gives max_speed in 'kmh', but skill follow_carrot takes it in m/s as 'max_speed_mps'
# suggest: max_speed_mps
mission:
  name: wrong_unit_key
tree:
  follow_carrot: {max_speed_kmh: 0.9}
