# expect: 7:7: skill wait is missing the required parameter 'duration_s'
mission:
  name: missing_required
tree:
  sequence:
    - log: {message: waiting}
    - wait: {}
