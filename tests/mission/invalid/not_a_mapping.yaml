# expect: 2:1: a mission file must be a mapping
- mission
- tree
