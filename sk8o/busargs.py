"""Bus options shared by every command that talks to the bus (and the security ones `sk8o router` takes)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from bus.config import BusConfig, BusConfigError

SECURITY_HELP = ("Loopback only unless told otherwise. To reach another machine use tls/ endpoints with a "
                 "CA, this identity's certificate and key (mutual TLS); see docs/security.md.")


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("bus (Zenoh)", SECURITY_HELP)
    g.add_argument("--robot", default=None, help="robot name in the keys sk8o/<robot>/... (default sk8o)")
    g.add_argument("--mode", choices=["peer", "client", "router"], default=None,
                   help="Zenoh mode (default peer: the sk8o processes of this machine, on 127.0.0.1 only)")
    g.add_argument("--connect", action="append", default=None, metavar="ENDPOINT",
                   help="endpoint to connect to, e.g. tls/192.168.1.10:7447 (repeatable)")
    g.add_argument("--listen", action="append", default=None, metavar="ENDPOINT",
                   help="endpoint to listen on (repeatable; default tcp/127.0.0.1:0 for a peer); "
                   "anything but loopback should be tls/")
    g.add_argument("--no-scouting", action="store_true",
                   help="no automatic discovery (no loopback rendezvous, no gossip): only explicit endpoints")
    g.add_argument("--bus-config", type=Path, default=None, metavar="FILE",
                   help="YAML file with a 'bus' section (mode, connect, listen, robot, tls, ...); paths in "
                   "it are relative to the file")
    add_security_arguments(g)


def add_security_arguments(g: argparse._ArgumentGroup | argparse.ArgumentParser) -> None:
    """TLS, access control and raw Zenoh config: they override the bus config file's settings."""
    g.add_argument("--tls-root-ca", type=Path, default=None, metavar="PEM",
                   help="CA certificate that signed the router's and the clients' certificates (tls.root_ca)")
    g.add_argument("--tls-cert", type=Path, default=None, metavar="PEM",
                   help="this identity's certificate; its common name is what access control sees "
                   "(tls.certificate)")
    g.add_argument("--tls-key", type=Path, default=None, metavar="PEM", help="its private key (tls.private_key)")
    g.add_argument("--no-mtls", action="store_true",
                   help="server-only TLS: do not present or demand client certificates (tls.mtls: false)")
    g.add_argument("--access-control", type=Path, default=None, metavar="JSON5",
                   help="Zenoh access_control section to enforce, e.g. deploy/secure/acl.json5 (the router)")
    g.add_argument("--zenoh-config", type=Path, default=None, metavar="FILE",
                   help="raw Zenoh JSON5 config for settings sk8o does not expose (it may not set mode, "
                   "endpoints, scouting, TLS files or access control)")


def _absolute(path: Path) -> str:
    return str(path.expanduser().absolute())


def bus_config_data(args: argparse.Namespace) -> tuple[dict[str, Any], Path | None]:
    """The bus settings of ``--bus-config`` overridden by the command line, and the file's directory."""
    data: dict[str, Any] = {}
    base_dir: Path | None = None
    if getattr(args, "bus_config", None):
        import yaml

        path: Path = args.bus_config
        if not path.is_file():
            raise SystemExit(f"{path}: no such bus config file")
        try:
            doc = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
            raise SystemExit(f"{path}{where}: not YAML: {getattr(exc, 'problem', exc)}") from None
        section = doc.get("bus", doc) if isinstance(doc, dict) else None
        if not isinstance(section, dict):
            raise SystemExit(f"{path}: expected a mapping (a 'bus' section), got {type(section).__name__}")
        data = dict(section)
        base_dir = path.parent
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
    tls_cli: dict[str, str | bool] = {key: _absolute(getattr(args, opt)) for key, opt in
               (("root_ca", "tls_root_ca"), ("certificate", "tls_cert"), ("private_key", "tls_key"))
               if getattr(args, opt, None)}
    if getattr(args, "no_mtls", False):
        tls_cli["mtls"] = False
    if tls_cli:
        file_tls = data.get("tls")
        data["tls"] = {**(file_tls if isinstance(file_tls, dict) else {}), **tls_cli}
    for key in ("access_control", "zenoh_config"):
        if getattr(args, key, None):
            data[key] = _absolute(getattr(args, key))
    return data, base_dir


def bus_config_from_args(args: argparse.Namespace) -> BusConfig:
    """The BusConfig the command line asks for (one-line exit on any mistake)."""
    return bus_config_from_data(*bus_config_data(args))


def bus_config_from_data(data: dict[str, Any], base_dir: Path | None = None) -> BusConfig:
    try:
        return BusConfig.from_dict(data, base_dir)
    except (BusConfigError, TypeError) as exc:
        raise SystemExit(f"bus config: {exc}") from None
