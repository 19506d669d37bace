# expect: 10:34: unknown key 'targte' in subtree go
# suggest: target
mission:
  name: subtree_unknown_argument
subtrees:
  go:
    parameters: {target: {type: point2}}
    tree: {sequence: [{set_goal: {goal: $target}}, plan, follow_carrot]}
tree:
  go: {target: {x: 1.0, y: 0.0}, targte: {x: 2.0, y: 0.0}}
