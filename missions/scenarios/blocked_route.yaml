# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: the short route is blocked out of sight; replan and go round by the east gap.
scenario:
  name: blocked_route
  description: the short route is blocked out of sight; replan and go round by the east gap
mission: ../reach_goal.yaml
world: blocked_route
parameters:
  goal: {x: 1.0, y: 5.5}
run: {pose_source: truth, max_sim_s: 240}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  replans: {min: 1}
  messages:
    - {topic: plan/path, where: {trigger: blocked}}   # replanned because the path was blocked
