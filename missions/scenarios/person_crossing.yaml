# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: as the robot sets off across the lab, a person walks across its path 1.8 m ahead, at a
# walking pace, and stops by the far wall. The camera sees the person (colour and depth); the map marks
# them and clears the cells again once they are seen free, so the robot waits or goes round, and then
# drives on through where the person was. Any contact with the person fails the run.
scenario:
  name: person_crossing
  description: a person walks across the path ahead; wait or go round, never touch, then drive on
mission: ../reach_goal.yaml
world: lab
run: {pose_source: truth, max_sim_s: 240}
events:
  - name: a person crosses
    when: {near: {point: [0.3, 0.09], radius_m: 0.25}}
    do: {actor: {name: visitor, path: [[1.8, -1.4], [1.8, 1.9]], speed_mps: 0.6}}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
  replans: {min: 1}   # the person was in the way: the robot planned again
  messages:
    - {topic: log, where: {message: {matches: "person 'visitor' starts walking"}}}
