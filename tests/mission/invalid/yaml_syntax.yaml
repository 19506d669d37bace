# expect: 7:20: YAML syntax error: expected ',' or '}', but got ':' (while parsing a flow mapping started at line 6)
mission:
  name: yaml_syntax
tree:
  sequence:
    - plan: {planner: bfs
    - follow_carrot: {}
