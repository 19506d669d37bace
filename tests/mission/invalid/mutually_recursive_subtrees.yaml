# expect: 7:29: recursive subtree: back -> there -> back
# expect: 11:11: recursive subtree: there -> back -> there
mission:
  name: mutually_recursive_subtrees
subtrees:
  there:
    tree: {sequence: [plan, back]}
  back:
    tree:
      sequence:
        - there
tree: there
