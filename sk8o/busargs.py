"""Bus options shared by every command that talks to the bus."""

from __future__ import annotations

import argparse
from pathlib import Path

from bus.config import BusConfig, BusConfigError


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("bus (Zenoh)")
    g.add_argument("--robot", default=None, help="robot name in the keys sk8o/<robot>/... (default sk8o)")
    g.add_argument("--mode", choices=["peer", "client", "router"], default=None,
                   help="Zenoh mode (default peer: the embedded single-machine setup)")
    g.add_argument("--connect", action="append", default=None, metavar="ENDPOINT",
                   help="endpoint to connect to, e.g. tcp/192.168.1.10:7447 (repeatable)")
    g.add_argument("--listen", action="append", default=None, metavar="ENDPOINT",
                   help="endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable)")
    g.add_argument("--no-scouting", action="store_true",
                   help="disable multicast and gossip scouting (only explicit endpoints)")
    g.add_argument("--bus-config", type=Path, default=None, metavar="FILE",
                   help="YAML file with a 'bus' section (mode, connect, listen, robot, ...)")


def bus_config_from_args(args: argparse.Namespace) -> BusConfig:
    data: dict = {}
    if getattr(args, "bus_config", None):
        import yaml

        path: Path = args.bus_config
        if not path.exists():
            raise SystemExit(f"{path}: no such bus config file")
        doc = yaml.safe_load(path.read_text()) or {}
        data = dict(doc.get("bus", doc))
    for key in ("robot", "mode"):
        if getattr(args, key, None):
            data[key] = getattr(args, key)
    if getattr(args, "connect", None):
        data["connect"] = args.connect
    if getattr(args, "listen", None):
        data["listen"] = args.listen
    if getattr(args, "no_scouting", False):
        data["multicast_scouting"] = False
        data["gossip_scouting"] = False
    try:
        return BusConfig.from_dict(data)
    except (BusConfigError, TypeError) as exc:
        raise SystemExit(f"bus config: {exc}") from None
