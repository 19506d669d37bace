# All errors of a file are reported in one run, not just the first.
# expect: 12:7: unknown node kind 'initialise_floor'
# suggest: initialise_floor_plane
# expect: 13:42: skill map_while_stationary parameter 'duration_s': expected a number in s
# expect: 14:31: skill plan parameter 'inflation_cells': expected an integer, got number 2.5
# expect: 15:7: skill wait is missing the required parameter 'duration_s'
# expect: 16:38: unknown reference '$speed'
mission:
  name: many_errors
tree:
  sequence:
    - initialise_floor: {}
    - map_while_stationary: {duration_s: seven}
    - plan: {inflation_cells: 2.5}
    - wait
    - follow_carrot: {max_speed_mps: $speed}
