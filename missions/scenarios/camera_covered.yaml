# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: the lens is covered for 2 s mid-drive: stop, relocalise, continue.
scenario:
  name: camera_covered
  description: the lens is covered for 2 s mid-drive; stop, relocalise, continue
mission: ../reach_goal.yaml
world: lab
run: {pose_source: slam, max_sim_s: 240}
events:
  - name: lens covered
    when: {at_s: 15.0}
    do: {cover_camera: {for_s: 2.0}}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  tracking_lost_s: {min: 1.5, max: 3.5}
  sequence:
    - {topic: slam/tracking, where: {state: LOST}}
    - {topic: slam/tracking, where: {state: RELOCALISED}}
