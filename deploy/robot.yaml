# sk8o robot config: how the robot side runs (the mission YAML says what it does).
# Every key is optional; the values shown are the defaults (the thesis' SK8O).
# Check it with:  python3 -c "from robot.config import load_robot_config as l; print(l('robot.yaml'))"

robot: sk8o                     # keys are sk8o/<robot>/...

bus:                            # Zenoh: the robot is a client of the router it runs itself
  mode: client
  connect: [tcp/127.0.0.1:7447] # the router on this machine (sk8o router: loopback by default)
  multicast_scouting: false
  gossip_scouting: false

camera:                         # RealSense D455
  enabled: true
  serial: null                  # null: the first camera found
  width: 640
  height: 480
  fps: 15
  recording: null               # a .db3/.bag to play instead of the camera (relative to this file)
  realtime: true
  timeout_s: 1.0                # no frames for this long: camera lost (nothing is published)
  require_usb3: true

lcm:                            # the motor controller and the joystick
  url: udpm://239.255.76.67:7667?ttl=0
  motion_ref_channel: SK8O_MOTION_REF
  joystick_channel: SK8O_JOYSTICK
  robot_state_channel: SK8O_ROBOT_STATE
  record: null                  # an MCAP file for the raw LCM bytes of the link

bridge:
  rate_hz: 15                   # motion references per second
  silence_s: 0.3                # no cmd/motors for this long: the bridge sends zero itself
  watch: [arbiter, executive, slam]  # a node whose liveliness token goes away: zero at once
  pose_timeout_s: 0.3           # no slam/pose or slam/tracking for this long while not in MANUAL: zero

scale:                          # robot reference units: velocity_ref at velocity_mps, yaw_rate_ref at yaw_rate_dps
  velocity_ref: 8.0
  velocity_mps: 0.25
  yaw_rate_ref: 1.0
  yaw_rate_dps: 30.0
  max_velocity_ref: 8.0         # never send more than this, whatever the bus says
  max_yaw_rate_ref: 1.0

joystick:                       # full stick deflection
  max_speed_mps: 0.25
  max_yaw_rate_dps: 30.0
  deadzone: 0.05
  estop_button: 1               # B: engage the e-stop
  clear_button: 7               # START with the dead-man held: release it (the local release)

limits:                         # enforced by the arbiter on every command
  max_speed_mps: 0.25
  max_yaw_rate_dps: 30.0

arbiter:
  watchdog_s: 0.3
  manual_hold_s: 0.5
  rate_hz: 15
  pose_timeout_s: 0.3           # autonomy needs SLAM alive (a pose or a tracking status this often)
