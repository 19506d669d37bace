"""A real router that enforces the shipped access control (deploy/secure/acl.json5) over mutual TLS.

Certificates are made once per session in a temporary directory; the router runs in this process
(robot.router.open_router, the code `sk8o router` runs) on a free loopback TLS port, and each test
connects real client sessions with the example's bus configs (deploy/secure/*.yaml).
"""

from __future__ import annotations

import threading
from collections import defaultdict

import pytest
import yaml

from bus import Bus, BusConfig, Node, free_tcp_endpoint
from common.received import Received
from robot.router import open_router
from tests.security.pki import SECURE, Pki, make_pki

TIMEOUT_S = 5.0
ROLE_CONFIG = {"robot": "robot", "operator": "operator", "safety-officer": "safety-officer",
               "stranger": "operator", "rogue": "robot"}


@pytest.fixture(scope="session")
def pki(tmp_path_factory) -> Pki:
    return make_pki(tmp_path_factory.mktemp("pki"))


def example(name: str) -> dict:
    """The 'bus' section of deploy/secure/NAME.yaml."""
    return dict(yaml.safe_load((SECURE / f"{name}.yaml").read_text())["bus"])


def router_bus_config(pki: Pki, endpoint: str, acl: bool = True) -> BusConfig:
    """deploy/secure/router.yaml on ``endpoint``, certificates from ``pki``."""
    data = example("router") | {"listen": [endpoint]}
    data["access_control"] = str(SECURE / "acl.json5") if acl else None
    return BusConfig.from_dict(data, pki.root)


class Router:
    """An in-process router and a way to connect identities to it."""

    def __init__(self, pki: Pki, acl: bool = True) -> None:
        self.pki = pki
        self.endpoint = free_tcp_endpoint("tls")
        self.config = router_bus_config(pki, self.endpoint, acl)
        self.session = open_router(self.config)
        self.buses: list[Bus] = []
        self.nodes: list[Node] = []

    def client_config(self, identity: str, **tls) -> BusConfig:
        data = example(ROLE_CONFIG[identity]) | {"connect": [self.endpoint]}
        data["tls"] = self.pki.tls(identity) | tls
        return BusConfig.from_dict(data, self.pki.root)

    def node(self, identity: str, name: str | None = None) -> Node:
        """A node named ``name`` on a fresh client session with ``identity``'s certificate."""
        bus = Bus(self.client_config(identity))
        self.buses.append(bus)
        node = Node(name or identity, bus)
        self.nodes.append(node)
        return node

    def close_clients(self) -> None:
        for node in self.nodes:
            node.close()
        for bus in self.buses:
            bus.close()
        self.nodes.clear()
        self.buses.clear()

    def close(self) -> None:
        self.close_clients()
        self.session.close()


@pytest.fixture(scope="module")
def secure_router(pki):
    r = Router(pki)
    yield r
    r.close()


@pytest.fixture
def router(secure_router):
    """The module's enforcing router; the sessions a test opens are closed after it."""
    yield secure_router
    secure_router.close_clients()


@pytest.fixture
def open_router_without_acl(pki):
    r = Router(pki, acl=False)
    yield r
    r.close()


class Inbox:
    """Everything a node receives on some topics, with an event per topic (no sleeps)."""

    def __init__(self, node: Node, topics: list[str]) -> None:
        self.got: dict[str, list[Received]] = defaultdict(list)
        self._events: dict[str, threading.Event] = defaultdict(threading.Event)
        self._lock = threading.Lock()
        for t in topics:
            node.subscribe(t, lambda r: self._put(r))

    def _put(self, r: Received) -> None:
        with self._lock:
            self.got[r.topic].append(r)
            self._events[r.topic].set()

    def wait(self, topic: str, timeout_s: float = TIMEOUT_S) -> bool:
        return self._events[topic].wait(timeout_s)

    def topics(self) -> set[str]:
        with self._lock:
            return {t for t, msgs in self.got.items() if msgs}
