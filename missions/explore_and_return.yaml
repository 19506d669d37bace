# yaml-language-server: $schema=./mission.schema.json
# Drive out to a goal, look around while standing there, and come back to the start pose
# (the map origin), replanning on the way back through the map built on the way out.
mission:
  name: explore_and_return
  description: Go to a goal, map there for a while, then return to the start.
  world: lab

parameters:
  goal: {type: point2, default: {x: 5.5, y: 1.0}, doc: "the free east side of the lab, map frame"}
  start: {type: point2, default: {x: 0.0, y: 0.0}, doc: the start pose is the map origin}
  max_speed_mps: {type: float, default: 0.2, min: 0.0, max: 0.25}
  leg_timeout_s: {type: float, default: 120.0, min: 1.0}

subtrees:
  leg:
    description: go to a target under the tracking guard, replanning held while rates are excessive; give up after a timeout
    parameters:
      target: {type: point2}
    tree:
      sequence:
        - set_goal: {goal: $target}
        - timeout:
            duration_s: $leg_timeout_s
            child:
              guard:
                condition: {stop_on_tracking_loss: {relocalise_timeout_s: 10.0}}
                child:
                  reactive_fallback:
                    - goal_reached: {goal: $target}
                    - sequence:
                        - plan: {goal: $target}
                        - parallel:
                            policy: success_on_one
                            children:
                              - while:
                                  condition: pause_on_excessive_rate
                                  child: {replan: {goal: $target, period_s: 1.5}}
                              - follow_carrot: {max_speed_mps: $max_speed_mps}

tree:
  sequence:
    - initialise_floor_plane: {timeout_s: 10.0}
    - map_while_stationary: {duration_s: 7.5}
    - leg: {name: out to the goal, target: $goal}
    - map_while_stationary: {name: look around, duration_s: 3.0}
    - leg: {name: back to the start, target: $start}
    - log: {message: back at the start}
