"""Zenoh session configuration: the embedded default, client/router deployments and isolated tests.

Nothing listens beyond loopback unless a config says so (docs/security.md). The embedded default is a
peer that listens on 127.0.0.1 only and meets the other sk8o processes of this machine at a well-known
loopback endpoint, the *rendezvous*: the first process listens there as well, every process connects
to it, and gossip over those connections meshes the rest. Zenoh's multicast scouting is off by default:
its scout socket takes Hello messages from any address, so a host on the LAN could make a loopback-only
peer connect out to it. The router listens on tcp/127.0.0.1:7447 unless told otherwise.

Across machines the nodes take `mode: client` with the router's endpoint, over `tls/...` with mutual
TLS (`tls`) and, on the router, Zenoh access control by certificate common name (`access_control`).
Tests use `BusConfig.isolated(...)`: no scouting, no rendezvous, an explicit loopback endpoint, so two
test runs on one machine never see each other.
"""

from __future__ import annotations

import ipaddress
import json
import re
import socket
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import zenoh

MODES = ("peer", "client", "router")

DEFAULT_PEER_LISTEN = "tcp/127.0.0.1:0"
DEFAULT_ROUTER_LISTEN = "tcp/127.0.0.1:7447"
# Where the sk8o peers of one machine meet (TCP 7448: next to Zenoh's 7446 scouting and 7447 router).
LOOPBACK_RENDEZVOUS = "tcp/127.0.0.1:7448"

# Zenoh keys that BusConfig writes itself: a raw `zenoh_config` file may not set them too.
OWNED_ZENOH_KEYS = ("mode", "listen/endpoints", "connect/endpoints", "scouting/multicast/enabled",
                    "scouting/gossip/enabled", "transport/link/tls/root_ca_certificate",
                    "transport/link/tls/listen_certificate", "transport/link/tls/listen_private_key",
                    "transport/link/tls/connect_certificate", "transport/link/tls/connect_private_key",
                    "transport/link/tls/enable_mtls", "transport/link/tls/verify_name_on_connect",
                    "access_control")


class BusConfigError(ValueError):
    """A bus configuration that Zenoh would reject or that makes no sense."""


def zenoh_error_text(exc: BaseException) -> str:
    """Zenoh's message on one line, without the Rust source location it appends."""
    text = re.sub(r"\s+at /\S+\.rs:\d+\.?", "", str(exc)).strip()
    parsed = re.search(r'msg: "(.*?)", location: Some\(Location \{ line: (\d+), column: (\d+)', text, re.S)
    if parsed:  # a JSON5 parse error: keep the expectation and where
        msg = parsed.group(1).replace("\\n", "\n")
        hints = [ln.strip().lstrip("= ") for ln in msg.splitlines() if ln.strip().startswith("=")]
        text = f"line {parsed.group(2)} column {parsed.group(3)}: {hints[-1] if hints else msg}"
    return " ".join(text.split()).rstrip("!. ")


def _file(value: Any, what: str, base_dir: Path | None) -> Path:
    if not isinstance(value, (str, Path)) or not str(value):
        raise BusConfigError(f"{what} must be a file path, got {value!r}")
    path = Path(value).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    if not path.is_file():
        raise BusConfigError(f"{what}: no such file {path}")
    return path.resolve()


def _bool(value: Any, what: str) -> bool:
    if not isinstance(value, bool):
        raise BusConfigError(f"{what} must be true or false, got {value!r}")
    return value


@dataclass(frozen=True)
class TlsConfig:
    """TLS for `tls/...` endpoints: the private CA, this identity's certificate and key, mutual TLS.

    One certificate serves both sides of the link (Zenoh's listen_* and connect_* settings): the router
    listens with it, a client presents it. With ``mtls`` a listener demands a client certificate signed
    by ``root_ca`` and a connector presents its own; the router's access control reads its common name.
    """

    root_ca: Path
    certificate: Path | None = None
    private_key: Path | None = None
    mtls: bool = True
    verify_name: bool = True

    KEYS = ("root_ca", "certificate", "private_key", "mtls", "verify_name")

    def __post_init__(self) -> None:
        for name in ("root_ca", "certificate", "private_key"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _file(value, f"tls.{name}", None))
        _bool(self.mtls, "tls.mtls")
        _bool(self.verify_name, "tls.verify_name")
        if (self.certificate is None) != (self.private_key is None):
            raise BusConfigError("tls.certificate and tls.private_key go together (a certificate and its key)")
        if self.mtls and self.certificate is None:
            raise BusConfigError("tls.mtls needs tls.certificate and tls.private_key (this identity)")

    @classmethod
    def from_dict(cls, data: Any, base_dir: Path | None = None) -> "TlsConfig":
        if not isinstance(data, dict):
            raise BusConfigError(f"tls must be a mapping with {', '.join(cls.KEYS)}, got {data!r}")
        unknown = set(data) - set(cls.KEYS)
        if unknown:
            raise BusConfigError(f"unknown tls setting(s) {sorted(unknown)}; known: {list(cls.KEYS)}")
        if data.get("root_ca") is None:
            raise BusConfigError("tls.root_ca is required: the CA certificate that signed the router and clients")
        kwargs = dict(data)
        for name in ("root_ca", "certificate", "private_key"):
            if kwargs.get(name) is not None:
                kwargs[name] = _file(kwargs[name], f"tls.{name}", base_dir)
        return cls(**kwargs)

    def zenoh_items(self) -> dict[str, Any]:
        items: dict[str, Any] = {"root_ca_certificate": str(self.root_ca), "enable_mtls": self.mtls,
                                 "verify_name_on_connect": self.verify_name}
        if self.certificate is not None:
            items |= {"listen_certificate": str(self.certificate), "listen_private_key": str(self.private_key),
                      "connect_certificate": str(self.certificate), "connect_private_key": str(self.private_key)}
        return {f"transport/link/tls/{k}": v for k, v in items.items()}


def _endpoint_host(ep: str) -> str:
    address = ep.split("/", 1)[1].split("#", 1)[0].split("?", 1)[0]
    host = address.rsplit(":", 1)[0] if ":" in address else address
    return host.strip("[]")


def is_loopback_endpoint(ep: str) -> bool:
    """True for tcp/tls/udp endpoints on 127.0.0.0/8, ::1 or localhost (and for unix sockets)."""
    proto = ep.split("/", 1)[0]
    if proto.startswith("unixsock"):
        return True
    host = _endpoint_host(ep)
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def load_access_control(path: Path) -> str:
    """The JSON5 text of a Zenoh `access_control` section, checked by Zenoh itself."""
    text = path.read_text()
    probe = zenoh.Config()
    try:
        probe.insert_json5("access_control", text)
    except zenoh.ZError as exc:
        raise BusConfigError(f"access_control {path}: {zenoh_error_text(exc)} (the file holds Zenoh's "
                             "access_control object itself: enabled, default_permission, rules, subjects, "
                             "policies)") from None
    if json.loads(probe.get_json("access_control/enabled")) is not True:
        raise BusConfigError(f"access_control {path}: 'enabled' is not true, so nothing would be enforced")
    return text


def load_zenoh_config(path: Path) -> zenoh.Config:
    """A raw Zenoh JSON5/YAML config file, refused when it sets a key the bus config owns."""
    try:
        conf = zenoh.Config.from_file(str(path))
    except zenoh.ZError as exc:
        raise BusConfigError(f"zenoh_config {path}: {zenoh_error_text(exc)}") from None
    default = zenoh.Config()
    clash = [k for k in OWNED_ZENOH_KEYS if conf.get_json(k) != default.get_json(k)]
    if clash:
        raise BusConfigError(f"zenoh_config {path} sets {', '.join(clash)}: say that in the bus config "
                             "(mode, listen, connect, scouting, tls, access_control) instead")
    return conf


@dataclass(frozen=True)
class BusConfig:
    """One process's Zenoh settings; `to_zenoh()` writes only real Zenoh keys, Zenoh checks them too."""

    mode: str = "peer"
    listen: tuple[str, ...] = ()  # empty: tcp/127.0.0.1:0 (peer), tcp/127.0.0.1:7447 (router)
    connect: tuple[str, ...] = ()
    robot: str = "sk8o"
    multicast_scouting: bool = False  # Zenoh's LAN scouting: unauthenticated, opt-in only
    gossip_scouting: bool = True
    lease_ms: int | None = None
    shared_memory: bool = True
    # Peers with gossip on meet here (None: no rendezvous). Off with --no-scouting and in isolated().
    rendezvous: str | None = LOOPBACK_RENDEZVOUS
    tls: TlsConfig | None = None
    access_control: Path | None = None  # a JSON5 file with Zenoh's access_control section (the router)
    zenoh_config: Path | None = None  # a raw Zenoh config file under the settings above

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise BusConfigError(f"bus mode '{self.mode}' is not one of {', '.join(MODES)}")
        if self.mode == "client" and not self.connect and not self.multicast_scouting:
            raise BusConfigError("a client needs router endpoints in 'connect' (or multicast scouting)")
        if not self.robot or "/" in self.robot or "*" in self.robot:
            raise BusConfigError(f"robot name '{self.robot}' must be a non-empty key chunk without / or *")
        for ep in (*self.listen, *self.connect):
            if not isinstance(ep, str) or "/" not in ep:
                raise BusConfigError(f"endpoint '{ep}' must look like tcp/127.0.0.1:7447")
        if self.rendezvous is not None:
            if not (isinstance(self.rendezvous, str) and self.rendezvous.startswith("tcp/")
                    and is_loopback_endpoint(self.rendezvous) and not self.rendezvous.endswith(":0")):
                raise BusConfigError(f"rendezvous '{self.rendezvous}' must be a fixed loopback TCP endpoint "
                                     "such as tcp/127.0.0.1:7448 (or null for none)")
        tls_endpoints = [ep for ep in (*self.listen, *self.connect) if ep.startswith(("tls/", "quic/"))]
        if tls_endpoints and self.tls is None:
            raise BusConfigError(f"endpoint '{tls_endpoints[0]}' needs a 'tls' section "
                                 "(root_ca, certificate, private_key; docs/security.md)")
        if self.tls is not None:
            if not isinstance(self.tls, TlsConfig):
                raise BusConfigError(f"tls must be a TlsConfig, got {self.tls!r}")
            open_plain = [ep for ep in self.listen if ep.startswith("tcp/") and not is_loopback_endpoint(ep)]
            if open_plain:
                raise BusConfigError(f"listen '{open_plain[0]}' would take unauthenticated plain TCP beside TLS; "
                                     f"listen on tls/{open_plain[0][4:]} instead")
            if any(ep.startswith("tls/") for ep in self.listen) and self.tls.certificate is None:
                raise BusConfigError("listening on tls/... needs tls.certificate and tls.private_key")
        for name in ("access_control", "zenoh_config"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _file(value, name, None))
        if self.access_control is not None:
            load_access_control(self.access_control)
        if self.zenoh_config is not None:
            load_zenoh_config(self.zenoh_config)

    @classmethod
    def isolated(cls, listen: str | None = None, connect: str | None = None, robot: str = "sk8o",
                 mode: str = "peer", lease_ms: int | None = None) -> "BusConfig":
        """A session that only talks over the given loopback endpoints (tests, parallel runs)."""
        return cls(mode=mode, listen=(listen,) if listen else (), connect=(connect,) if connect else (),
                   robot=robot, multicast_scouting=False, gossip_scouting=False, lease_ms=lease_ms,
                   rendezvous=None)

    @classmethod
    def known_keys(cls) -> list[str]:
        return [f.name for f in fields(cls)]

    @classmethod
    def from_dict(cls, data: dict[str, Any], base_dir: Path | None = None) -> "BusConfig":
        """From a config file's `bus` section; relative file paths are taken from ``base_dir``."""
        known = set(cls.known_keys())
        unknown = set(data) - known
        if unknown:
            raise BusConfigError(f"unknown bus setting(s) {sorted(unknown)}; known: {sorted(known)}")
        kwargs = dict(data)
        for key in ("listen", "connect"):
            if key in kwargs:
                value = kwargs[key]
                if value is None:
                    kwargs[key] = ()
                elif isinstance(value, str):
                    kwargs[key] = (value,)
                elif isinstance(value, (list, tuple)):
                    kwargs[key] = tuple(value)
                else:
                    raise BusConfigError(f"{key} must be an endpoint or a list of endpoints, got {value!r}")
        for key in ("multicast_scouting", "gossip_scouting", "shared_memory"):
            if key in kwargs:
                _bool(kwargs[key], key)
        if kwargs.get("tls") is not None and not isinstance(kwargs["tls"], TlsConfig):
            kwargs["tls"] = TlsConfig.from_dict(kwargs["tls"], base_dir)
        for key in ("access_control", "zenoh_config"):
            if kwargs.get(key) is not None:
                kwargs[key] = _file(kwargs[key], key, base_dir)
        return cls(**kwargs)

    # --- what Zenoh gets ---------------------------------------------------------------------
    def listen_endpoints(self) -> list[str]:
        """The endpoints this session listens on (loopback unless the config names others)."""
        eps = list(self.listen)
        if not eps and self.mode == "peer":
            eps = [DEFAULT_PEER_LISTEN]
        elif not eps and self.mode == "router":
            eps = [DEFAULT_ROUTER_LISTEN]
        if self.uses_rendezvous():
            # Only the first process gets the port; for the others failing to listen there is normal.
            eps.append(f"{self.rendezvous}#exit_on_failure=false")
        return eps

    def connect_endpoints(self) -> list[str]:
        eps = list(self.connect)
        if self.uses_rendezvous() and self.rendezvous is not None:  # the first implies the second
            eps.append(self.rendezvous)
        return eps

    def uses_rendezvous(self) -> bool:
        """Peers with gossip meet at the rendezvous; gossip then meshes them (peers do not route)."""
        return self.mode == "peer" and self.gossip_scouting and self.rendezvous is not None

    def to_zenoh(self) -> zenoh.Config:
        conf = load_zenoh_config(self.zenoh_config) if self.zenoh_config else zenoh.Config()
        items: dict[str, Any] = {
            "mode": self.mode,
            "scouting/multicast/enabled": self.multicast_scouting,
            "scouting/gossip/enabled": self.gossip_scouting,
            "listen/endpoints": self.listen_endpoints(),
            "connect/endpoints": self.connect_endpoints(),
        }
        if self.lease_ms is not None:
            items["transport/link/tx/lease"] = int(self.lease_ms)
        if not self.shared_memory:
            items["transport/shared_memory/enabled"] = False
        if self.tls is not None:
            items |= self.tls.zenoh_items()
        try:
            for key, value in items.items():
                conf.insert_json5(key, json.dumps(value))
            if self.access_control is not None:
                conf.insert_json5("access_control", load_access_control(self.access_control))
        except zenoh.ZError as exc:
            raise BusConfigError(f"Zenoh refuses the bus config: {zenoh_error_text(exc)}") from None
        return conf


def free_tcp_endpoint(protocol: str = "tcp") -> str:
    """A loopback endpoint (tcp/ or tls/) on a port that is free right now (for isolated sessions)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    return f"{protocol}/127.0.0.1:{port}"
