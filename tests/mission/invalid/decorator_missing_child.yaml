# expect: 5:3: timeout has no 'child'
mission:
  name: decorator_missing_child
tree:
  timeout: {duration_s: 10.0}
