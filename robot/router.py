"""A Zenoh router as a Python session in router mode (no other router package installs here).

Robot and laptop nodes run as clients that connect to it; it routes between them. One per setup,
usually on the robot, listening on every interface: `sk8o router --listen tcp/0.0.0.0:7447`.
"""

from __future__ import annotations

import threading

import zenoh

from bus.config import BusConfig
from bus.node import install_signal_handlers

DEFAULT_LISTEN = ("tcp/0.0.0.0:7447",)


def open_router(listen: tuple[str, ...] = DEFAULT_LISTEN, connect: tuple[str, ...] = (),
                scouting: bool = False) -> zenoh.Session:
    """A router session listening on ``listen`` (and peering with other routers in ``connect``)."""
    config = BusConfig(mode="router", listen=tuple(listen), connect=tuple(connect),
                       multicast_scouting=scouting, gossip_scouting=scouting)
    return zenoh.open(config.to_zenoh())


def run_router(listen: tuple[str, ...] = DEFAULT_LISTEN, connect: tuple[str, ...] = (), scouting: bool = False,
               stop: threading.Event | None = None) -> int:
    """Route until SIGINT/SIGTERM (or ``stop``)."""
    stop = stop or threading.Event()
    session = open_router(listen, connect, scouting)
    install_signal_handlers(stop)
    print(f"zenoh router {session.zid()} listening on {', '.join(listen)}", flush=True)
    try:
        while not stop.wait(0.2):
            pass
    finally:
        session.close()
    return 0
