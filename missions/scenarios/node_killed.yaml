# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: perception (SLAM and mapping) dies 3 s into the drive and comes back 4 s later with its
# state lost, as a restarted process would. The arbiter's pose gate stops the robot (no pose for more
# than 0.3 s); the executive holds the drive; once perception is back with a fresh map the drive goes on.
scenario:
  name: node_killed
  description: perception killed mid-drive and restarted; stop, then resume and reach the goal
mission: ../reach_goal.yaml
world: lab
run: {pose_source: truth, max_sim_s: 240}
events:
  - name: perception dies
    when: {skill_active: follow_carrot, after_s: 3.0}
    do: {kill_node: {node: perception, restart_after_s: 4.0}}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
  messages:
    - {topic: log, where: {message: {matches: "perception dies: node 'perception' killed"}}}
    - {topic: log, where: {message: {matches: "node 'perception' restarted"}}}
