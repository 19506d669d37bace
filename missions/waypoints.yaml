# yaml-language-server: $schema=./mission.schema.json
# Visit a list of goals in turn. Each visit sets the goal from the waypoint list, then plans and
# drives there under the tracking guard, replanning held while the camera turns too fast; a visit
# is retried once if driving fails.
mission:
  name: waypoints
  description: Initialise, map, then visit three waypoints in order.
  world: empty

parameters:
  waypoints:
    type: points2
    default:
      - {x: 2.0, y: 0.0}
      - {x: 2.0, y: 1.5}
      - {x: 0.5, y: 1.5}
    doc: goals in the map frame, metres, visited in order
  max_speed_mps: {type: float, default: 0.2, min: 0.0, max: 0.25}

subtrees:
  drive_to_goal:
    description: plan, then replan (held while rates are excessive) and follow the carrot to the blackboard goal
    parameters:
      speed_mps: {type: float, default: 0.2}
    tree:
      guard:
        condition: stop_on_tracking_loss
        child:
          sequence:
            - plan
            - parallel:
                policy: success_on_one
                children:
                  - while: {condition: pause_on_excessive_rate, child: {replan: {period_s: 1.5}}}
                  - sequence:
                      - follow_carrot: {max_speed_mps: $speed_mps}
                      - goal_reached
  visit:
    description: make waypoint `index` the goal and drive to it
    parameters:
      index: {type: int}
    tree:
      sequence:
        name: visit waypoint
        children:
          - set_goal: {waypoints: $waypoints, index: $index}
          - retry:
              attempts: 2
              child:
                drive_to_goal: {speed_mps: $max_speed_mps}
          - log: {message: waypoint reached}

tree:
  sequence:
    - initialise_floor_plane
    - map_while_stationary: {duration_s: 7.5}
    - visit: {index: 0}
    - visit: {index: 1}
    - visit: {index: 2}
