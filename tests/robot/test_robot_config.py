"""Robot config YAML: defaults are the thesis' robot, every mistake names file:line:column and the key."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import pytest

from robot.config import RobotConfigError, load_robot_config, parse_robot_config

EXAMPLE = Path(__file__).resolve().parents[2] / "deploy" / "robot.yaml"


def parse(text: str, **kw):
    return parse_robot_config(textwrap.dedent(text), "robot.yaml", **kw)


def test_the_shipped_example_is_valid_and_equals_the_defaults_but_for_the_bus():
    example = load_robot_config(EXAMPLE)
    defaults = parse("{}")
    assert example.bus.mode == "client" and example.bus.connect == ("tcp/127.0.0.1:7447",)
    for name in ("scale", "joystick", "limits", "camera", "lcm_url", "channels", "silence_s", "watch"):
        assert getattr(example, name) == getattr(defaults, name), name


def test_defaults_are_the_thesis_robot():
    c = parse("")
    assert c.scale.to_robot(0.25, math.radians(30.0))[:2] == (pytest.approx(8.0), pytest.approx(1.0))
    assert c.limits.max_speed_mps == 0.25
    assert (c.camera.width, c.camera.height, c.camera.fps) == (640, 480, 15)
    assert c.silence_s == 0.3


def test_values_are_read_into_their_settings(tmp_path):
    c = parse("""\
        robot: sk8o-2
        bus: {mode: client, connect: [tcp/10.0.0.2:7447]}
        camera: {recording: runs/lab.db3, timeout_s: 0.5}
        lcm: {url: "udpm://239.255.76.67:7700?ttl=0"}
        scale: {velocity_ref: 16, velocity_mps: 0.25}
        limits: {max_yaw_rate_dps: 20}
        """, base_dir=tmp_path)
    assert c.robot == "sk8o-2" and c.bus.robot == "sk8o-2"
    assert c.camera.recording == tmp_path / "runs" / "lab.db3"
    assert c.lcm_url.endswith(":7700?ttl=0")
    assert c.scale.ref_per_mps == pytest.approx(64.0)
    assert c.limits.max_yaw_rate_rps == pytest.approx(math.radians(20))


def test_camera_can_be_disabled():
    assert parse("camera: {enabled: false}").camera is None


@pytest.mark.parametrize("text, line, key, message", [
    ("lcm:\n  urll: x\n", 2, "lcm.urll", "did you mean 'url'"),
    ("camra: {}\n", 1, "camra", "did you mean 'camera'"),
    ("bridge:\n  rate_hz: 15\n  silence_s: -1\n", 3, "bridge.silence_s", "in [0.05, 5]"),
    ("scale:\n  yaw_rate_dps: fast\n", 2, "scale.yaw_rate_dps", "expected a number"),
    ("camera:\n  fps: 15.5\n", 2, "camera.fps", "expected an integer"),
    ("camera:\n  require_usb3: yes please\n", 2, "camera.require_usb3", "true or false"),
    ("bus:\n  mode: server\n", 2, "bus.mode", "is not one of"),
    ("robot: a/b\n", 1, "robot", "without /"),
    ("scale: [1, 2]\n", 1, "scale", "expected a mapping"),
    ("camera: {fps: 15\n", 1, "(yaml)", "not valid YAML"),
])
def test_mistakes_name_file_line_and_key(text, line, key, message):
    with pytest.raises(RobotConfigError) as err:
        parse_robot_config(text, "robot.yaml")
    e = err.value
    assert (e.path, e.key) == ("robot.yaml", key)
    assert e.line == line or key == "(yaml)"
    assert message in str(e)
    assert str(e).startswith(f"robot.yaml:{e.line}:{e.column}: {key}: ")


def test_missing_file_is_reported_by_name(tmp_path):
    with pytest.raises(RobotConfigError, match="no such robot config file"):
        load_robot_config(tmp_path / "robot.yaml")


def test_the_bus_section_takes_tls_with_paths_relative_to_the_config_file(tmp_path):
    """The robot side can run the secure setup of docs/security.md from one robot config."""
    certs = tmp_path / "certs"
    certs.mkdir()
    for name in ("ca.pem", "robot.pem", "robot.key"):
        (certs / name).write_text("-----BEGIN-----\n")
    config = tmp_path / "robot.yaml"
    config.write_text(textwrap.dedent("""\
        bus:
          mode: client
          connect: [tls/192.168.1.10:7447]
          tls: {root_ca: certs/ca.pem, certificate: certs/robot.pem, private_key: certs/robot.key}
        """))
    bus = load_robot_config(config).bus
    assert bus.tls is not None and bus.tls.root_ca == certs / "ca.pem" and bus.tls.mtls
    config.write_text("bus:\n  tls: {root_ca: certs/missing.pem}\n")
    with pytest.raises(RobotConfigError, match="missing.pem"):
        load_robot_config(config)
