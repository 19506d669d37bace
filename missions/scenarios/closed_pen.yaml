# yaml-language-server: $schema=../mission.schema.json
# Scenario: a goal inside a closed pen: a clean 'no path' in bounded time, no contact.
# The default mission's tree (missions/reach_goal.yaml) in world 'closed_pen'.
mission:
  name: closed_pen
  description: the goal is inside a closed pen; fail cleanly with no path, without contact
  world: closed_pen

parameters:
  goal:
    type: point2
    default: {x: 3.8, y: 0.0}
    doc: goal in the map frame (x forward from the start pose, y left), metres
  max_speed_mps:
    type: float
    default: 0.25
    min: 0.0
    max: 0.25
    doc: forward speed at zero heading error
  attempts:
    type: int
    default: 3
    min: 1
    max: 20
    doc: drives tried in all, with recovery between them
  pause_yaw_rate_dps:
    type: float
    default: 45.0
    min: 1.0
    max: 360.0
    doc: yaw rate above which mapping pauses and replanning is held (SLAM blurs)
  replan_period_s: 1.5
  mapping_duration_s: 7.5

subtrees:
  recover:
    description: Nav2-style recovery between drive attempts; each action may fail without ending the recovery.
    tree:
      sequence:
        name: recover
        children:
          - force_success: {child: {back_up: {distance_m: 0.3}}}
          - force_success: {child: {clear_local_map: {radius_m: 0.8}}}
          - wait: {duration_s: 2.0}
          - force_success: {child: {rotate_in_place: {towards: goal}}}

tree:
  sequence:
    name: reach goal
    children:
      - initialise_floor_plane: {timeout_s: 10.0}
      - map_while_stationary: {duration_s: $mapping_duration_s}
      - set_goal: {goal: $goal}
      - recovery:
          name: drive with recovery
          attempts: $attempts
          child:
            sequence:
              name: plan and drive
              children:
                - plan: {planner: bfs}
                - guard:
                    name: stop on tracking loss
                    condition:
                      stop_on_tracking_loss: {stale_after_s: 0.3, relocalise_timeout_s: 5.0}
                    child:
                      parallel:
                        name: drive to goal
                        policy: success_on_one
                        children:
                          - guard:
                              name: pause on excessive rate
                              condition:
                                pause_on_excessive_rate: {max_yaw_rate_dps: $pause_yaw_rate_dps, max_pitch_rate_dps: 30.0}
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
          recovery: recover
      - log: {message: goal reached}
