"""Shared fixtures: isolated Zenoh sessions (no scouting, loopback endpoints on free ports)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HELPERS = Path(__file__).resolve().parent / "helpers"


@pytest.fixture
def endpoint() -> str:
    """A free loopback endpoint for one test's private bus."""
    from bus.config import free_tcp_endpoint

    return free_tcp_endpoint()


@pytest.fixture
def bus_pair(endpoint):
    """Two connected, isolated sessions: (listener, connector)."""
    from bus import Bus, BusConfig

    a = Bus(BusConfig.isolated(listen=endpoint))
    b = Bus(BusConfig.isolated(connect=endpoint))
    yield a, b
    b.close()
    a.close()


@pytest.fixture
def bus(endpoint):
    """One isolated session listening on its own endpoint (other processes connect to it)."""
    from bus import Bus, BusConfig

    a = Bus(BusConfig.isolated(listen=endpoint))
    yield a
    a.close()


def python_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")])
    return env


def helper_cmd(name: str, *args: str) -> list[str]:
    return [sys.executable, str(HELPERS / name), *args]
