# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: the thesis drive, but 2 s after the first plan a box lands on the planned path, 3 m ahead.
# The map has it only once the camera sees it: the path is then blocked, the robot replans round it.
scenario:
  name: box_dropped
  description: a box lands on the path after the first plan; replan and go round it without contact
mission: ../reach_goal.yaml
world: lab
run: {pose_source: truth, max_sim_s: 240}
events:
  - name: box drops
    when: {message: {topic: plan/path, where: {ok: true}}, after_s: 2.0}
    do: {spawn_box: {name: dropped, centre: [3.0, 0.9], size: [0.6, 0.6], height_m: 0.5}}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
  replans: {min: 1}
  messages:
    - {topic: plan/path, where: {trigger: blocked}}   # replanned because the box blocked the path
