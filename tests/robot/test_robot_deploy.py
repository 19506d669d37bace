"""Deployment: the robot side from a config, never the simulator, and robot + executive over a router."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest

from bus import Bus, BusConfig, Node, free_tcp_endpoint
from bus_schemas import sk8o_msgs_pb2 as m
from robot.config import parse_robot_config
from robot.launch import RobotLaunchError, start_robot
from tests.conftest import python_env
from tests.robot.lcm_kit import LcmCollector, check_lcm_loopback, private_lcm_url

STUB = Path(__file__).with_name("executive_stub.py")


def expect_line(proc: subprocess.Popen, text: str, timeout_s: float = 30.0) -> str:
    """Block until the child prints a line containing ``text`` (its readiness signal)."""
    found: list[str] = []
    done = threading.Event()

    def read() -> None:
        for line in proc.stdout:
            if text in line:
                found.append(line)
                done.set()
                return
        done.set()

    threading.Thread(target=read, daemon=True).start()
    if not done.wait(timeout_s) or not found:
        proc.kill()
        raise AssertionError(f"{proc.args}: never printed '{text}' (exit {proc.poll()}): {proc.stderr.read()}")
    return found[0]


def spawn(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, *args], env=python_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_missing_camera_stops_the_robot_side_with_the_reason_and_no_fallback():
    from robot.rs_import import import_pyrealsense2

    rs = import_pyrealsense2()

    if len(rs.context().query_devices()) > 0:
        pytest.skip("a RealSense is connected to this machine")
    url = private_lcm_url()
    ep = free_tcp_endpoint()
    config = parse_robot_config(textwrap.dedent(f"""\
        bus: {{mode: peer, listen: [{ep}], multicast_scouting: false, gossip_scouting: false}}
        lcm: {{url: "{url}"}}
        """), "robot.yaml")
    with pytest.raises(RobotLaunchError, match="no RealSense camera is connected") as err:
        start_robot(config)
    assert str(err.value).startswith("robot.yaml: ")


def test_launch_command_exits_2_with_a_config_error(tmp_path):
    bad = tmp_path / "robot.yaml"
    bad.write_text("lcm:\n  urll: x\n")
    proc = subprocess.run([sys.executable, "-m", "robot.launch", "--config", str(bad)], env=python_env(),
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert f"{bad}:2:3: lcm.urll: unknown key" in proc.stderr


@pytest.fixture(scope="module")
def small_recording(tmp_path_factory):
    from common.camera import D455_640x480
    from robot.realsense_recording import write_recording
    from sim.render import Renderer
    from sim.render_view import camera_pose_at
    from sim.world import load_world

    renderer = Renderer(load_world("lab"), D455_640x480.scaled(160, 120), seed=1)
    x, y, yaw = renderer.world.start_pose
    path = tmp_path_factory.mktemp("deploy") / "lab.db3"
    write_recording(path, [renderer.render(camera_pose_at(x, y, yaw + 0.05 * i)) for i in range(8)])
    return path


def test_robot_and_executive_processes_exchange_over_a_router_in_client_mode(tmp_path, small_recording):
    router_ep = free_tcp_endpoint()
    lcm_url = private_lcm_url()
    check_lcm_loopback(lcm_url)
    config = tmp_path / "robot.yaml"
    config.write_text(textwrap.dedent(f"""\
        bus: {{mode: client, connect: [{router_ep}], multicast_scouting: false, gossip_scouting: false}}
        camera: {{recording: {small_recording}, realtime: true}}
        lcm: {{url: "{lcm_url}"}}
        """))
    refs = LcmCollector(lcm_url, "SK8O_MOTION_REF")
    procs: list[subprocess.Popen] = []
    viewer = None
    try:
        router = spawn("-m", "sk8o.cli", "router", "--listen", router_ep)
        procs.append(router)
        expect_line(router, "listening on")
        robot = spawn("-m", "robot.launch", "--config", str(config))
        procs.append(robot)
        viewer = Node("viewer", Bus(BusConfig.isolated(connect=router_ep, mode="client")))
        frames, auto_seen = threading.Event(), threading.Event()
        viewer.subscribe("camera/rgbd", lambda r: frames.set())
        viewer.subscribe("cmd/motors", lambda r: auto_seen.set() if r.msg.mode == m.MotorCommand.AUTO else None)
        expect_line(robot, "robot side running")
        executive = spawn(str(STUB), router_ep, "0.2", "0.15", "client", "slam")
        procs.append(executive)
        expect_line(executive, "ready")

        t_moving, moving = refs.wait_for(lambda r: r.mode == m.MotorCommand.AUTO and not r.bridge_zero,
                                         timeout_s=20.0)
        assert moving.velocity_ref == pytest.approx(0.2 * 32.0)
        assert moving.yaw_rate_ref == pytest.approx(0.15 / (3.141592653589793 / 6), rel=1e-5)
        assert frames.wait(10.0), "camera/rgbd from the robot side never reached the laptop side"
        # The bridge passes each cmd/motors on at once: the LCM reference may beat the laptop's copy.
        assert auto_seen.wait(5.0), "no AUTO cmd/motors reached the laptop side"

        executive.kill()
        t_zero, _ = refs.wait_for(lambda r: r.bridge_zero, after=t_moving)
        robot.send_signal(signal.SIGTERM)
        assert robot.wait(timeout=15) == 0
        after_kill = [r for t, r in list(refs.items) if t >= t_zero]
        assert all(r.velocity_ref == 0.0 and r.yaw_rate_ref == 0.0 for r in after_kill)
    finally:
        if viewer is not None:
            viewer.close()
        refs.close()
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()


def test_started_stack_records_the_lcm_link_into_a_given_writer_and_closes_with_zero(tmp_path):
    from mcap.reader import make_reader

    from bus_schemas.lcm_gen.sk8o_lcm import motion_ref_t
    from common.recording import McapRecordingWriter

    url = private_lcm_url()
    check_lcm_loopback(url)
    ep = free_tcp_endpoint()
    config = parse_robot_config(textwrap.dedent(f"""\
        bus: {{mode: peer, listen: [{ep}], multicast_scouting: false, gossip_scouting: false}}
        camera: {{enabled: false}}
        lcm: {{url: "{url}"}}
        """), "robot.yaml")
    refs = LcmCollector(url, "SK8O_MOTION_REF")
    writer = McapRecordingWriter(tmp_path / "run.mcap")
    stack = start_robot(config, lcm_writer=writer)
    try:
        assert {n.name for n in stack.nodes} == {"bridge", "arbiter"}
        refs.wait_for(lambda r: r.seq >= 3)
    finally:
        stack.close()
        refs.close()
    writer.finish()
    with open(tmp_path / "run.mcap", "rb") as f:
        sent = [motion_ref_t.decode(msg.data) for _, ch, msg in make_reader(f).iter_messages()
                if ch.topic == "lcm/SK8O_MOTION_REF"]
    assert len(sent) >= 3
    assert sent[-1].bridge_zero and sent[-1].velocity_ref == 0.0
