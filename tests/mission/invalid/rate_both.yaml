# expect: 5:3: rate needs exactly one of 'frequency_hz' or 'period_s'
mission:
  name: rate_both
tree:
  rate:
    frequency_hz: 2.0
    period_s: 1.5
    child: replan
