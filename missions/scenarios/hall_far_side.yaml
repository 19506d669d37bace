# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: across the 20 x 20 m hall to the far side.
scenario:
  name: hall_far_side
  description: across the 20 x 20 m hall to the far side
mission: ../reach_goal.yaml
world: hall
parameters:
  goal: {x: 16.0, y: 0.0}
run: {pose_source: truth, max_sim_s: 240}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
