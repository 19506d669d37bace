# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: down the corridor and through the door into the side room.
scenario:
  name: corridor_door
  description: down the corridor and through the door into the side room
mission: ../reach_goal.yaml
world: corridor
parameters:
  goal: {x: 5.6, y: 2.4}
run: {pose_source: truth, max_sim_s: 240}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
