# Bus config of the operator's laptop (docs/security.md): a client of the robot's router over TLS,
# as the identity "sk8o-operator" (mission commands, cmd/manual; sees every topic).
#   sk8o mission pause --bus-config deploy/secure/operator.yaml
#   sk8o view --bus-config deploy/secure/operator.yaml
# Replace ROBOT by a name or address given to make_certs.py --router-host.
# Paths are relative to this file (copy certs/ca.pem, certs/operator.pem and certs/operator-key.pem).
bus:
  mode: client
  connect: [tls/ROBOT:7447]
  multicast_scouting: false
  gossip_scouting: false
  tls:
    root_ca: certs/ca.pem
    certificate: certs/operator.pem   # CN sk8o-operator
    private_key: certs/operator-key.pem
    mtls: true
