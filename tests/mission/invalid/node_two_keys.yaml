# expect: 6:7: a tree node is a mapping with exactly one key, the node kind; got timeout, child
mission:
  name: node_two_keys
tree:
  sequence:
    - timeout: {duration_s: 5.0}
      child: plan
