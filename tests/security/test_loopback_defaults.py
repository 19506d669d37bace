"""Nothing listens beyond loopback by default: the configs the code produces and the sockets Zenoh opens.

The sockets are read from /proc (this process, and a second real process), before and after opening a
session, so the test sees what Zenoh actually binds, not only what it was told.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import uuid
from pathlib import Path

import pytest

from bus import Bus, BusConfig, Node, free_tcp_endpoint
from bus.config import LOOPBACK_RENDEZVOUS, is_loopback_endpoint
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m
from robot.router import DEFAULT_LISTEN, open_router, router_config
from sk8o.busargs import add_bus_arguments, bus_config_from_args
from tests.conftest import python_env
from tests.security.sockets import LISTEN, is_loopback, listening

pytestmark = pytest.mark.skipif(not Path("/proc/self/net/tcp").exists(), reason="needs Linux /proc")
HELPER = Path(__file__).with_name("rendezvous_peer.py")
TIMEOUT_S = 10.0


def zenoh_view(config: BusConfig) -> dict:
    z = config.to_zenoh()
    return {key: json.loads(z.get_json(key)) for key in
            ("mode", "listen/endpoints", "connect/endpoints", "scouting/multicast/enabled",
             "scouting/gossip/enabled")}


def cli_config(*argv: str) -> BusConfig:
    import argparse

    parser = argparse.ArgumentParser()
    add_bus_arguments(parser)
    return bus_config_from_args(parser.parse_args(list(argv)))


def test_the_default_peer_listens_on_loopback_and_meets_at_the_loopback_rendezvous():
    view = zenoh_view(BusConfig())
    assert view == {
        "mode": "peer",
        "listen/endpoints": ["tcp/127.0.0.1:0", f"{LOOPBACK_RENDEZVOUS}#exit_on_failure=false"],
        "connect/endpoints": [LOOPBACK_RENDEZVOUS],
        "scouting/multicast/enabled": False,  # its scout socket would take Hellos from the LAN
        "scouting/gossip/enabled": True,
    }
    assert all(is_loopback_endpoint(ep) for ep in view["listen/endpoints"] + view["connect/endpoints"])
    assert zenoh_view(cli_config()) == view  # a command with no bus options


def test_no_scouting_and_isolated_sessions_have_no_rendezvous():
    for config in (cli_config("--no-scouting"), BusConfig.isolated(listen="tcp/127.0.0.1:5999")):
        view = zenoh_view(config)
        assert view["connect/endpoints"] == [] and not view["scouting/gossip/enabled"]
        assert all(LOOPBACK_RENDEZVOUS not in ep for ep in view["listen/endpoints"])


def test_the_default_router_listens_on_loopback_7447(monkeypatch):
    assert DEFAULT_LISTEN == ("tcp/127.0.0.1:7447",)
    assert zenoh_view(router_config())["listen/endpoints"] == ["tcp/127.0.0.1:7447"]
    seen: list[BusConfig] = []
    monkeypatch.setattr("robot.router.run_router", lambda config: seen.append(config) or 0)
    from sk8o.cli import main

    assert main(["router"]) == 0  # `sk8o router` with no options
    assert zenoh_view(seen[0])["listen/endpoints"] == ["tcp/127.0.0.1:7447"]
    assert not zenoh_view(seen[0])["scouting/multicast/enabled"]


def test_a_router_binds_exactly_its_endpoint_and_nothing_of_zenohs_defaults():
    endpoint = free_tcp_endpoint()
    before = listening()
    session = open_router(router_config(listen=(endpoint,)))
    try:
        opened = listening() - before
    finally:
        session.close()
    port = int(endpoint.rsplit(":", 1)[1])
    assert opened == {("tcp", "127.0.0.1", port, LISTEN)}


def test_a_default_peer_binds_loopback_tcp_only_and_no_scouting_socket():
    rendezvous = free_tcp_endpoint()  # the default config, on a private rendezvous port
    before = listening()
    with Bus(BusConfig(rendezvous=rendezvous)):
        opened = listening() - before
    tcp = {s for s in opened if s[0].startswith("tcp")}
    assert tcp and all(is_loopback(host) for _, host, _, _ in tcp), opened
    assert int(rendezvous.rsplit(":", 1)[1]) in {port for _, _, port, _ in tcp}  # the first one holds it
    assert not {s for s in opened if s[0].startswith("udp")}, "a UDP (scouting) socket was opened"


def test_two_processes_find_each_other_through_the_rendezvous_on_loopback_only():
    rendezvous = free_tcp_endpoint()
    helper = subprocess.Popen([sys.executable, str(HELPER), rendezvous], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=python_env())
    try:
        assert helper.stdout.readline().strip() == "ready", helper.stderr.read()
        node = Node("operator", Bus(BusConfig(rendezvous=rendezvous)), owns_bus=True)
        request_id = uuid.uuid4().hex
        answered = threading.Event()
        node.subscribe("executive/status",
                       lambda r: answered.set() if r.msg.command_id == request_id else None)
        pub = node.publisher("executive/command")
        try:
            assert wait_for_match(pub, TIMEOUT_S), "the two processes never met"
            pub.publish(m.OperatorCommand(action=m.OperatorCommand.PAUSE, request_id=request_id))
            assert answered.wait(TIMEOUT_S), "no answer from the other process"
            sockets = listening(helper.pid)
        finally:
            node.close()
        assert {s for s in sockets if s[0].startswith("tcp")}, sockets
        assert all(is_loopback(host) for proto, host, _, _ in sockets if proto.startswith("tcp")), sockets
        assert not {s for s in sockets if s[0].startswith("udp")}, sockets
        assert int(rendezvous.rsplit(":", 1)[1]) in {port for _, _, port, _ in sockets}
    finally:
        helper.stdin.close()
        try:
            helper.wait(timeout=TIMEOUT_S)
        except subprocess.TimeoutExpired:
            helper.kill()
