# expect: 2:1: the mission has no 'tree'
mission:
  name: missing_tree
  description: no tree at all
