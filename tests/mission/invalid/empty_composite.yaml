# expect: 7:7: empty composite: fallback has no children
mission:
  name: empty_composite
tree:
  sequence:
    - plan
    - fallback: []
