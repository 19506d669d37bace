# expect: 6:17: skill wait parameter 'duration_s': expected a number in s, got string 'long'
mission:
  name: wrong_type
tree:
  wait:
    duration_s: long
