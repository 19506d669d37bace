# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: a goal inside a closed pen: a clean 'no path' in bounded time, no contact.
scenario:
  name: closed_pen
  description: the goal is inside a closed pen; fail cleanly with no path, without contact
mission: ../reach_goal.yaml
world: closed_pen
parameters:
  goal: {x: 3.8, y: 0.0}
run: {pose_source: truth, max_sim_s: 120}
expect:
  result: failed
  reason: "no path.*unreachable|unreachable.*no path"
  sim_time_s: 90        # a clean no-path, not a time limit
  path_length_m: 10.0   # it looks round the pen, it does not wander
  min_clearance_m: 0.05
