# The router of the two-machine setup (docs/security.md): TLS on every interface, client certificates
# required (mutual TLS), Zenoh access control by certificate common name (acl.json5).
#   python3 deploy/secure/make_certs.py --router-host ROBOT_NAME --router-host ROBOT_IP   # once
#   sk8o router --bus-config deploy/secure/router.yaml
# Paths are relative to this file.
bus:
  mode: router
  listen: [tls/0.0.0.0:7447]          # the robot's own nodes come in on tls/127.0.0.1:7447 too
  tls:
    root_ca: certs/ca.pem             # clients must present a certificate signed by this CA
    certificate: certs/router.pem     # its names (make_certs.py --router-host) are what clients check
    private_key: certs/router-key.pem
    mtls: true
  access_control: acl.json5
