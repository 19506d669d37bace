"""Zenoh session configuration: the embedded default, client/router deployments and isolated tests.

The embedded default is a peer on loopback: every node of `sk8o sim` shares one machine, no router
runs. Across machines the same nodes take `mode: client` with a router's endpoint. Tests use
`BusConfig.isolated(...)`: multicast and gossip scouting off and an explicit loopback endpoint, so two
test runs on one machine never see each other.
"""

from __future__ import annotations

import json
import socket
from dataclasses import dataclass, field
from typing import Any

import zenoh

MODES = ("peer", "client", "router")


class BusConfigError(ValueError):
    """A bus configuration that Zenoh would reject or that makes no sense."""


@dataclass(frozen=True)
class BusConfig:
    mode: str = "peer"
    listen: tuple[str, ...] = ()
    connect: tuple[str, ...] = ()
    robot: str = "sk8o"
    multicast_scouting: bool = True
    gossip_scouting: bool = True
    lease_ms: int | None = None
    shared_memory: bool = True

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise BusConfigError(f"bus mode '{self.mode}' is not one of {', '.join(MODES)}")
        if self.mode == "client" and not self.connect and not self.multicast_scouting:
            raise BusConfigError("a client needs router endpoints in 'connect' (or multicast scouting)")
        if not self.robot or "/" in self.robot or "*" in self.robot:
            raise BusConfigError(f"robot name '{self.robot}' must be a non-empty key chunk without / or *")
        for ep in (*self.listen, *self.connect):
            if "/" not in ep:
                raise BusConfigError(f"endpoint '{ep}' must look like tcp/127.0.0.1:7447")

    @classmethod
    def isolated(cls, listen: str | None = None, connect: str | None = None, robot: str = "sk8o",
                 mode: str = "peer", lease_ms: int | None = None) -> "BusConfig":
        """A session that only talks over the given loopback endpoints (tests, parallel runs)."""
        return cls(mode=mode, listen=(listen,) if listen else (), connect=(connect,) if connect else (),
                   robot=robot, multicast_scouting=False, gossip_scouting=False, lease_ms=lease_ms)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "BusConfig":
        known = {"mode", "listen", "connect", "robot", "multicast_scouting", "gossip_scouting",
                 "lease_ms", "shared_memory"}
        unknown = set(data) - known
        if unknown:
            raise BusConfigError(f"unknown bus setting(s) {sorted(unknown)}; known: {sorted(known)}")
        kwargs = dict(data)
        for key in ("listen", "connect"):
            if key in kwargs:
                value = kwargs[key]
                kwargs[key] = (value,) if isinstance(value, str) else tuple(value)
        return cls(**kwargs)

    def to_zenoh(self) -> zenoh.Config:
        conf = zenoh.Config()
        conf.insert_json5("mode", json.dumps(self.mode))
        conf.insert_json5("scouting/multicast/enabled", json.dumps(self.multicast_scouting))
        conf.insert_json5("scouting/gossip/enabled", json.dumps(self.gossip_scouting))
        if self.listen:
            conf.insert_json5("listen/endpoints", json.dumps(list(self.listen)))
        if self.connect:
            conf.insert_json5("connect/endpoints", json.dumps(list(self.connect)))
        if self.lease_ms is not None:
            conf.insert_json5("transport/link/tx/lease", json.dumps(int(self.lease_ms)))
        if not self.shared_memory:
            conf.insert_json5("transport/shared_memory/enabled", "false")
        return conf


def free_tcp_endpoint() -> str:
    """A loopback TCP endpoint on a port that is free right now (for isolated sessions)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    return f"tcp/127.0.0.1:{port}"
