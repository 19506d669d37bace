# expect: 5:19: skill plan parameter 'planner': 'dijkstra' is not one of: bfs, astar
mission:
  name: bad_choice
tree:
  plan: {planner: dijkstra}
