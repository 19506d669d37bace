# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: across a room of chairs on thin legs to the far corner.
scenario:
  name: chair_legs
  description: across a room of chairs on thin legs to the far corner
mission: ../reach_goal.yaml
world: cluttered
parameters:
  goal: {x: 5.4, y: 2.2}
run: {pose_source: truth, max_sim_s: 240}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
