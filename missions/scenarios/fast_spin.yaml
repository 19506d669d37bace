# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: the goal is behind the robot: turning on the spot must pause mapping.
scenario:
  name: fast_spin
  description: the goal is behind the robot; turning on the spot must pause mapping
mission: ../reach_goal.yaml
world: lab
parameters:
  goal: {x: 0.0, y: -1.6}
  pause_yaw_rate_dps: 20.0
run: {pose_source: truth, max_sim_s: 240}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  paused_s: {min: 0.5}
  messages:
    - {topic: perception/control, where: {action: PAUSE_MAPPING}}
