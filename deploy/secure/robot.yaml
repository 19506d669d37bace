# Bus config of every robot-side process in the two-machine setup (docs/security.md): a client of
# the router on this machine, over TLS, as the identity "sk8o-robot".
#   sk8o node arbiter --bus-config deploy/secure/robot.yaml    (and slam, perception, executive,
#   sk8o bridge, sk8o realsense: each with --bus-config deploy/secure/robot.yaml)
# Paths are relative to this file.
bus:
  mode: client
  connect: [tls/127.0.0.1:7447]       # the router's certificate names 127.0.0.1 and localhost
  multicast_scouting: false
  gossip_scouting: false
  tls:
    root_ca: certs/ca.pem
    certificate: certs/robot.pem      # CN sk8o-robot
    private_key: certs/robot-key.pem
    mtls: true
