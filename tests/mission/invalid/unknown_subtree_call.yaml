# expect: 11:7: unknown node kind 'viist'
# suggest: visit
mission:
  name: unknown_subtree_call
subtrees:
  visit:
    parameters: {target: {type: point2}}
    tree: {sequence: [{set_goal: {goal: $target}}, plan, follow_carrot]}
tree:
  sequence:
    - viist: {target: {x: 1.0, y: 0.0}}
