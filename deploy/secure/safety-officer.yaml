# Bus config of the safety officer (docs/security.md): the identity "sk8o-safety-officer", the only
# one besides the robot itself that may release a latched e-stop (cmd/estop/clear).
# Replace ROBOT by a name or address given to make_certs.py --router-host.
# Paths are relative to this file (copy certs/ca.pem, certs/safety-officer.pem and its key).
bus:
  mode: client
  connect: [tls/ROBOT:7447]
  multicast_scouting: false
  gossip_scouting: false
  tls:
    root_ca: certs/ca.pem
    certificate: certs/safety-officer.pem   # CN sk8o-safety-officer
    private_key: certs/safety-officer-key.pem
    mtls: true
