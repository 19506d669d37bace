# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# Scenario: a fallback to a second goal. The first goal is in a store room whose door is shut: the
# recovering drive must end in a clean "no path" (bounded attempts, no contact, no long wait on
# tracking) so that the fallback drives to the second goal and the mission succeeds.
scenario:
  name: two_exits
  description: try the goal behind the closed door, fall back to the reachable one
mission: ../fallback_goals.yaml
world: two_exits
run: {pose_source: truth, max_sim_s: 200}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
  min_clearance_m: 0.05
  sim_time_s: 150
  messages:
    - topic: executive/tree   # the first drive ended in failure before the fallback
      where: {nodes: {name: to the first goal, status: FAILURE}}
