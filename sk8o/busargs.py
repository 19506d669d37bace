"""Bus options shared by every command that talks to the bus (and the security ones `sk8o router` takes)."""

from __future__ import annotations

import argparse
import math
import socket
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from bus.config import BusConfig, BusConfigError

if TYPE_CHECKING:
    from bus import Bus

SECURITY_HELP = ("Loopback only unless told otherwise. To reach another machine use tls/ endpoints with a "
                 "CA, this identity's certificate and key (mutual TLS); see docs/security.md.")


PORT_PROTOCOLS = ("tcp", "udp", "tls", "quic", "ws")


def input_error(message: str) -> NoReturn:
    """Print a one-line input error and exit with status 2 (``SystemExit("text")`` would exit 1)."""
    print(message, file=sys.stderr)
    raise SystemExit(2)


def port(text: str) -> int:
    """argparse type for a TCP/UDP port: an integer 0..65535 (0 lets the OS pick)."""
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"port must be a whole number 0..65535, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"port must be 0..65535, got {value}")
    return value


def _number(text: str, expected: str, ok: Callable[[float], bool]) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and ok(value)):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return value


def seconds(text: str) -> float:
    """argparse type for a duration in seconds: a finite number >= 0."""
    return _number(text, "a finite number of seconds >= 0", lambda v: v >= 0)


def positive_seconds(text: str) -> float:
    """argparse type for a time limit or period in seconds: a finite number > 0."""
    return _number(text, "a finite number of seconds > 0", lambda v: v > 0)


def positive_number(text: str) -> float:
    """argparse type for a rate or speed factor: a finite number > 0."""
    return _number(text, "a finite number > 0", lambda v: v > 0)


def _whole(text: str, minimum: int) -> int:
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {minimum}, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {minimum}, got {value}")
    return value


def positive_int(text: str) -> int:
    """argparse type for a count: a whole number >= 1."""
    return _whole(text, 1)


def non_negative_int(text: str) -> int:
    """argparse type for a count where 0 means none: a whole number >= 0."""
    return _whole(text, 0)


def endpoint(text: str) -> str:
    """argparse type for a Zenoh endpoint PROTO/HOST:PORT; the port is checked like :func:`port`.

    Zenoh itself only says "invalid port value" when the session opens, or nothing at all for a
    connect endpoint, so a typo is caught here, before anything starts.
    """
    proto, sep, rest = text.partition("/")
    if not sep or not proto or not rest:
        raise argparse.ArgumentTypeError(f"endpoint must look like tcp/127.0.0.1:7447, got {text!r}")
    if proto not in PORT_PROTOCOLS:
        return text
    address = rest.split("#", 1)[0].split("?", 1)[0]
    host, colon, port_text = address.rpartition(":")
    if not colon or not host:
        raise argparse.ArgumentTypeError(f"endpoint {text!r} needs a port: {proto}/HOST:PORT")
    try:
        port(port_text)
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"endpoint {text!r}: {exc}") from None
    return text


def lcm_url(text: str) -> str:
    """argparse type for an LCM URL; a udpm:// port is checked like :func:`port`.

    liblcm prints its own "Bad multicast port" line and fails later with a vaguer message.
    """
    provider, sep, rest = text.partition("://")
    if not sep or not provider:
        raise argparse.ArgumentTypeError(f"LCM URL must look like udpm://239.255.76.67:7667?ttl=0, got {text!r}")
    address = rest.split("?", 1)[0]
    if provider == "udpm" and ":" in address:
        try:
            port(address.rpartition(":")[2])
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(f"LCM URL {text!r}: {exc}") from None
    return text


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("bus (Zenoh)", SECURITY_HELP)
    g.add_argument("--robot", default=None, help="robot name in the keys sk8o/<robot>/... (default sk8o)")
    g.add_argument("--mode", choices=["peer", "client", "router"], default=None,
                   help="Zenoh mode (default peer: the sk8o processes of this machine, on 127.0.0.1 only)")
    g.add_argument("--connect", action="append", type=endpoint, default=None, metavar="ENDPOINT",
                   help="endpoint to connect to, e.g. tls/192.168.1.10:7447 (repeatable)")
    g.add_argument("--listen", action="append", type=endpoint, default=None, metavar="ENDPOINT",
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
            input_error(f"{path}: no such bus config file")
        try:
            doc = yaml.safe_load(path.read_text()) or {}
        except (OSError, UnicodeDecodeError) as exc:
            input_error(f"{path}: cannot read the bus config: {exc}")
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
            input_error(f"{path}{where}: not YAML: {getattr(exc, 'problem', None) or exc}")
        section = doc.get("bus", doc) if isinstance(doc, dict) else None
        if not isinstance(section, dict):
            input_error(f"{path}: expected a mapping (a 'bus' section), got {type(section).__name__}")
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
        input_error(f"bus config: {exc}")


def _proto_host_port(ep: str) -> tuple[str, str, str]:
    proto, _, rest = ep.partition("/")
    host, _, port_text = rest.split("#", 1)[0].split("?", 1)[0].rpartition(":")
    return proto, host.strip("[]"), port_text


def _addresses(host: str) -> set[str]:
    try:
        return {host} | {str(info[4][0]) for info in socket.getaddrinfo(host, None)}
    except OSError:
        return {host}


def unreached(endpoints: Iterable[str], link_destinations: Iterable[str]) -> list[str]:
    """The endpoints no link goes to (same protocol and port, host equal or resolving to the link's)."""
    links = [_proto_host_port(d) for d in link_destinations]
    missing = []
    for ep in endpoints:
        proto, host, port_text = _proto_host_port(ep)
        hosts = _addresses(host)
        if not any(lp == proto and lport == port_text and lhost in hosts for lp, lhost, lport in links):
            missing.append(ep)
    return missing


def unreached_connect_endpoints(bus: "Bus") -> list[str]:
    """The ``connect`` endpoints this session has no link to now.

    Zenoh opens a peer session even when nothing listens at its connect endpoints (it keeps
    retrying), so a mistyped endpoint would otherwise look like an empty bus.
    """
    return unreached(bus.config.connect, (str(link.dst) for link in bus.session.info.links()))


def describe_bus(bus: "Bus") -> str:
    """Where a session looks for messages, for a message to a person ("connect tcp/...", ...)."""
    c = bus.config
    parts = [f"{what} {', '.join(eps)}" for what, eps in (("connect", c.connect), ("listen", c.listen)) if eps]
    if not parts:
        parts.append("the local peers" if c.uses_rendezvous() else f"{c.mode} mode, no endpoints")
    return f"robot {c.robot}, " + "; ".join(parts)
