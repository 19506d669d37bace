# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: corner rounding round a long obstacle seen from one side (a crate hides behind its far end).
scenario:
  name: long_wall
  description: goal behind a 3 m cabinet row whose far end and back were never seen; round it with room to spare
mission: ../reach_goal.yaml
world: long_wall
parameters:
  goal: {x: 3.4, y: 0.0}
run: {pose_source: truth, max_sim_s: 200}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
vary:
  seed: [0, 1]   # seed 1: the first version touched the hidden crate
