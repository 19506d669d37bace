# expect: 8:41: skill follow_carrot parameter 'lookahead_m': $target is a point2, expected float
mission:
  name: subtree_argument_type
subtrees:
  go:
    parameters:
      target: {type: point2}
    tree: {follow_carrot: {lookahead_m: $target}}
tree:
  go: {target: {x: 1.0, y: 0.0}}
