# expect: 5:3: unknown key 'descripton' in the mission header
# suggest: description
mission:
  name: unknown_header_key
  descripton: a typo in the header
tree: goal_reached
