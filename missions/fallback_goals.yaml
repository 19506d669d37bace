# yaml-language-server: $schema=./mission.schema.json
# A fallback to a second goal. The first goal is in a store room whose door is shut: the
# recovering drive must end in a clean "no path" (bounded attempts, no contact, no long wait on
# tracking) so that the fallback drives to the second goal and the mission succeeds.
mission:
  name: fallback_goals
  description: try the goal behind the closed door, fall back to the reachable one
  world: two_exits
parameters:
  first_goal:
    type: point2
    default: {x: 6.8, y: 2.5}
    doc: the preferred goal (in the store room behind the closed door), map frame, metres
  second_goal:
    type: point2
    default: {x: 6.8, y: -1.0}
    doc: where to go when the first goal cannot be reached, map frame, metres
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
  drive_to:
    description: the default mission's recovering drive to one goal
    parameters:
      target: {type: point2}
    tree:
      sequence:
        name: drive
        children:
          - set_goal: {goal: $target}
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

tree:
  sequence:
    name: reach a goal
    children:
      - initialise_floor_plane: {timeout_s: 10.0}
      - map_while_stationary: {duration_s: $mapping_duration_s}
      - fallback:
          name: first or second goal
          children:
            - drive_to: {name: to the first goal, target: $first_goal}
            - drive_to: {name: to the second goal, target: $second_goal}
      - log: {message: goal reached}
