# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: the goal is inside the desk island: fail with the reason, do not wander.
scenario:
  name: unreachable
  description: the goal is inside the desk island; fail with the reason, do not wander
mission: ../reach_goal.yaml
world: lab
parameters:
  goal: {x: 3.4, y: 0.0}
run: {pose_source: truth, max_sim_s: 240}
expect:
  result: failed
  reason: "inside an inflated obstacle|no path"
  path_length_m: 1.0   # it must not wander
