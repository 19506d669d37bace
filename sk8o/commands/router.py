"""`sk8o router`: a Zenoh router (a Python session in router mode) for the robot + laptop setup."""

from __future__ import annotations

import argparse
from pathlib import Path

from sk8o.busargs import endpoint


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "router", help="run a Zenoh router that robot and laptop nodes connect to as clients",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Route between Zenoh clients (robot-side nodes, executive, viewer). Start it once,\n"
        "usually on the robot; the others use '--mode client --connect ENDPOINT'. Stop with Ctrl-C.\n\n"
        "By default it listens on tcp/127.0.0.1:7447: only this machine's nodes can reach it. To open\n"
        "it to a second machine, listen on tls/ with mutual TLS and access control by certificate name:\n"
        "  sk8o router --bus-config deploy/secure/router.yaml\n"
        "or on the command line:\n"
        "  sk8o router --listen tls/0.0.0.0:7447 --tls-root-ca ca.pem --tls-cert router.pem \\\n"
        "      --tls-key router-key.pem --access-control deploy/secure/acl.json5\n"
        "docs/security.md has the steps, the certificates (deploy/secure/make_certs.py) and the policy.")
    p.add_argument("--listen", action="append", type=endpoint, default=None, metavar="ENDPOINT",
                   help="endpoint to listen on (repeatable; default tcp/127.0.0.1:7447); a plain tcp/ "
                   "endpoint beyond loopback lets anyone on the network use the bus")
    p.add_argument("--connect", action="append", type=endpoint, default=None, metavar="ENDPOINT",
                   help="another router to peer with (repeatable)")
    p.add_argument("--scouting", action="store_true", help="also answer multicast scouting on the LAN")
    p.add_argument("--bus-config", type=Path, default=None, metavar="FILE",
                   help="YAML with a 'bus' section for the router (listen, tls, access_control, ...), e.g. "
                   "deploy/secure/router.yaml; options given here override it")
    g = p.add_argument_group("security (TLS, access control)")
    from sk8o.busargs import add_security_arguments

    add_security_arguments(g)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from robot.router import run_router
    from sk8o.busargs import bus_config_data, bus_config_from_data, input_error

    data, base_dir = bus_config_data(args)
    if data.get("mode", "router") != "router":
        input_error(f"sk8o router: the bus config says mode {data['mode']}; a router's is 'router'")
    data["mode"] = "router"
    for key in ("multicast_scouting", "gossip_scouting"):  # off unless asked: a router has no peers to meet
        data[key] = True if args.scouting else data.get(key, False)
    return run_router(bus_config_from_data(data, base_dir))
