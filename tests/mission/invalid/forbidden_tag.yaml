# expect: 5:8: YAML tag '!!python/object/apply:os.system' is not allowed in a mission file
mission:
  name: forbidden_tag
tree:
  log: !!python/object/apply:os.system ["echo owned"]
