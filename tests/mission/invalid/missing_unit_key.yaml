# expect: 6:27: wrong unit: 'period' gives period without a unit, but skill replan takes it in s as 'period_s'
# suggest: period_s
mission:
  name: missing_unit_key
tree:
  replan: {margin_m: 0.3, period: 1.5}
