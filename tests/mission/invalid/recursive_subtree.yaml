# expect: 12:11: recursive subtree: patrol -> patrol
mission:
  name: recursive_subtree
subtrees:
  patrol:
    tree:
      sequence:
        - set_goal: {goal: {x: 1.0, y: 0.0}}
        - plan
        - follow_carrot
        - wait: {duration_s: 1.0}
        - patrol
tree: patrol
