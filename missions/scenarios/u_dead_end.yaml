# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: a 4 m deep U on the straight route, its back beyond the marking range: enter it, see the
# dead end, come out and go round without brushing the boxes hidden behind its panels.
scenario:
  name: u_dead_end
  description: a deep U-shaped dead end lies on the straight route; find the way round outside it
mission: ../reach_goal.yaml
world: u_dead_end
parameters:
  goal: {x: 7.0, y: 0.0}
run: {pose_source: truth, max_sim_s: 200}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
