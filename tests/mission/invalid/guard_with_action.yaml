# expect: 6:16: the condition of guard must be a condition, but follow_carrot is an action
mission:
  name: guard_with_action
tree:
  guard:
    condition: follow_carrot
    child: plan
