"""A Zenoh router as a Python session in router mode (no other router package installs here).

Robot and laptop nodes run as clients that connect to it; it routes between them. One per setup,
usually on the robot. By default it listens on tcp/127.0.0.1:7447 only (the robot's own nodes); to
let the laptop in, listen on tls/0.0.0.0:7447 with mutual TLS and access control, as in
deploy/secure/router.yaml (docs/security.md): `sk8o router --bus-config deploy/secure/router.yaml`.
"""

from __future__ import annotations

import sys
import threading

import zenoh

from bus.config import DEFAULT_ROUTER_LISTEN, BusConfig, is_loopback_endpoint, zenoh_error_text
from bus.node import BusOpenError, install_signal_handlers

DEFAULT_LISTEN = (DEFAULT_ROUTER_LISTEN,)


def router_config(listen: tuple[str, ...] = (), connect: tuple[str, ...] = (), scouting: bool = False,
                  **settings) -> BusConfig:
    """The router's BusConfig: ``listen`` (default loopback), other routers in ``connect``, scouting off
    unless asked; ``settings`` are further BusConfig fields (tls, access_control, zenoh_config)."""
    return BusConfig(mode="router", listen=tuple(listen), connect=tuple(connect),
                     multicast_scouting=scouting, gossip_scouting=scouting, **settings)


def open_router(config: BusConfig | None = None) -> zenoh.Session:
    """A router session for ``config`` (default: tcp/127.0.0.1:7447, no scouting)."""
    config = config or router_config()
    if config.mode != "router":
        raise BusOpenError(f"a router needs mode router, not {config.mode}")
    try:
        return zenoh.open(config.to_zenoh())
    except zenoh.ZError as exc:
        where = ", ".join(config.listen_endpoints())
        raise BusOpenError(f"cannot start the Zenoh router on {where}: {zenoh_error_text(exc)}") from None


def describe(config: BusConfig) -> str:
    """One line for the log: where it listens and what protects it."""
    parts = [f"listening on {', '.join(config.listen_endpoints())}"]
    if config.tls is not None:
        parts.append("TLS with client certificates (mutual)" if config.tls.mtls else "TLS (server only)")
    if config.access_control is not None:
        parts.append(f"access control {config.access_control}")
    return "; ".join(parts)


def exposure_warning(config: BusConfig) -> str:
    """A warning when the router takes unauthenticated links from beyond this machine ("" if none)."""
    exposed = [ep for ep in config.listen_endpoints()
               if not is_loopback_endpoint(ep) and (not ep.startswith(("tls/", "quic/"))
                                                    or config.tls is None or not config.tls.mtls)]
    if not exposed:
        return ""
    return (f"warning: {', '.join(exposed)} accepts unauthenticated clients from the network: anyone who "
            "reaches it can drive, re-goal or release the e-stop (docs/security.md)")


def run_router(config: BusConfig | None = None, stop: threading.Event | None = None) -> int:
    """Route until SIGINT/SIGTERM (or ``stop``)."""
    config = config or router_config()
    stop = stop or threading.Event()
    session = open_router(config)
    install_signal_handlers(stop)
    warning = exposure_warning(config)
    if warning:
        print(warning, file=sys.stderr, flush=True)
    print(f"zenoh router {session.zid()} {describe(config)}", flush=True)
    try:
        while not stop.wait(0.2):
            pass
    finally:
        session.close()
    return 0
