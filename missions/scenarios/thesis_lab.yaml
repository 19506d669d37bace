# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: the thesis' run in the lab world.
scenario:
  name: thesis_lab
  description: the thesis' run in the lab world, goal past the desk island
mission: ../reach_goal.yaml
world: lab
run: {pose_source: truth, max_sim_s: 240}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
