# expect: 9:3: subtree go is missing the required parameter 'target'
mission:
  name: subtree_missing_argument
subtrees:
  go:
    parameters: {target: {type: point2}}
    tree: {set_goal: {goal: $target}}
tree:
  go: {}
