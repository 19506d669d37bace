# yaml-language-server: $schema=../../scenarios/scenario.schema.json
# The default mission over 20 generated offices (sim/worldgen.py: rooms joined by doorways, desks and
# chairs on thin legs, cabinets, a narrow gap, an alcove), each to its first goal, which the generator
# guarantees reachable on the true map with room to spare. The report gives the success rate with its
# 95 % interval. Run: sk8o test missions/sweeps/offices.yaml --report out/
scenario:
  name: offices
  description: the default mission to the first goal of 20 generated offices
mission: ../reach_goal.yaml
goals_from_world: {goal: goal0}
run: {pose_source: truth, resolution: 320x240, max_sim_s: 240}
expect:
  result: succeeded
  distance_to_goal_m: 0.2
vary:
  world: {generate: office, count: 20, seed: 0}
