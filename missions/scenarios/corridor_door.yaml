# Scenario: down the corridor and through the door into the side room
mission:
  name: corridor_door
  description: down the corridor and through the door into the side room
  world: corridor

parameters:
  goal:
    type: point2
    default: {x: 5.6, y: 2.4}
    doc: goal in the map frame, metres
  max_speed_mps:
    type: float
    default: 0.25
    min: 0.0
    max: 0.25
    doc: forward speed at zero heading error
  replan_period_s: 1.5
  mapping_duration_s: 7.5

tree:
  sequence:
    name: reach goal
    children:
      - initialise_floor_plane: {timeout_s: 10.0}
      - map_while_stationary: {duration_s: $mapping_duration_s}
      - set_goal: {goal: $goal}
      - plan: {planner: bfs}
      - guard:
          name: stop on tracking loss
          condition:
            stop_on_tracking_loss: {stale_after_s: 0.3, relocalise_timeout_s: 10.0}
          child:
            parallel:
              name: drive to goal
              policy: success_on_one
              children:
                - guard:
                    name: pause on excessive rate
                    condition:
                      pause_on_excessive_rate: {max_yaw_rate_dps: 45.0, max_pitch_rate_dps: 30.0}
                    child:
                      replan: {period_s: $replan_period_s, margin_m: 0.3}
                - sequence:
                    name: follow until reached
                    children:
                      - follow_carrot:
                          lookahead_m: 0.5
                          max_speed_mps: $max_speed_mps
                          max_yaw_rate_dps: 30.0
                          tolerance_m: 0.15
                      - goal_reached: {tolerance_m: 0.15}
      - log: {message: goal reached}
