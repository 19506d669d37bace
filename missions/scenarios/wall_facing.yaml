# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: tracking lost facing a wall. The event below covers the lens for 12 s as the robot
# enters the plain alcove (longer than the tracking guard waits): recovery backs up along the trail on
# wheel odometry, tracking comes back, and the drive goes on. No contact, close to plain walls.
scenario:
  name: wall_facing
  description: to the back of a narrow plain alcove, close to walls where depth and tracking are weak
mission: ../reach_goal.yaml
world: wall_facing
parameters:
  goal: {x: 5.65, y: 0.0}
run: {pose_source: slam, max_sim_s: 200}
events:
  - name: lens dark in the alcove   # longer than the tracking-loss guard waits
    when: {near: {point: [4.9, 0.0], radius_m: 0.3}}
    do: {cover_camera: {for_s: 12.0}}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
  tracking_lost_s: {min: 11.0}
  messages:
    - topic: cmd/motors   # it retraced its trail while tracking was lost
      where: {speed_mps: {lt: 0.0}}
      while: {topic: slam/tracking, where: {state: LOST}}
