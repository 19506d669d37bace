# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: a narrow gap between tall cabinets with a turn right after it.
scenario:
  name: cabinet_gap
  description: through a 0.8 m gap between tall cabinets and round the next cabinet right after it
mission: ../reach_goal.yaml
world: cabinet_gap
parameters:
  goal: {x: 4.0, y: -1.5}
run: {pose_source: truth, max_sim_s: 200}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
