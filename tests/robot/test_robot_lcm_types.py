"""The committed LCM Python package is what lcm-gen makes of bus_schemas/lcm/*.lcm."""

from __future__ import annotations

import subprocess
import sys

import pytest

from bus_schemas import lcm_generate
from bus_schemas.lcm_gen.sk8o_lcm import joystick_t, motion_ref_t, robot_state_t
from tests.conftest import python_env


def test_generated_lcm_python_matches_the_lcm_sources():
    stale = lcm_generate.drift()
    assert not stale, f"run 'python3 -m bus_schemas.lcm_generate': stale {stale}"


def test_every_lcm_source_has_its_generated_module():
    generated = {p.stem for p in (lcm_generate.OUT_DIR / lcm_generate.PACKAGE).glob("*_t.py")}
    assert generated == {p.stem for p in lcm_generate.lcm_files()}


def test_a_hand_edit_of_a_generated_module_counts_as_drift(tmp_path):
    out = tmp_path / "gen"
    lcm_generate.generate(out)
    assert lcm_generate.drift(out) == []
    module = out / lcm_generate.PACKAGE / "motion_ref_t.py"
    module.write_text(module.read_text().replace("velocity_ref", "speed_ref"))
    assert lcm_generate.drift(out) == ["motion_ref_t.py"]


def test_check_command_passes_on_the_committed_package():
    proc = subprocess.run([sys.executable, "-m", "bus_schemas.lcm_generate", "--check"], env=python_env(),
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_types_round_trip_and_reject_foreign_bytes():
    ref = motion_ref_t()
    ref.utime, ref.seq, ref.velocity_ref, ref.yaw_rate_ref, ref.mode, ref.bridge_zero = 7, 3, 4.0, -0.5, 1, 0
    back = motion_ref_t.decode(ref.encode())
    assert (back.utime, back.seq, back.velocity_ref, back.yaw_rate_ref, back.mode) == (7, 3, 4.0, -0.5, 1)
    js = joystick_t()
    js.num_buttons, js.buttons, js.deadman = 3, [1, 0, 1], True
    assert list(joystick_t.decode(js.encode()).buttons) == [1, 0, 1]
    st = robot_state_t()
    st.balance_mode = "sitting"
    with pytest.raises(ValueError):
        motion_ref_t.decode(st.encode())


OLD_ROBOT_STATE_LCM = """package sk8o_lcm;
struct robot_state_t
{
    int64_t utime;
    float battery_v;
    boolean balancing;
    string balance_mode;
}
"""


def test_robot_state_from_a_board_without_measured_motion_is_refused_not_misread(tmp_path):
    import importlib.util

    source = tmp_path / "robot_state_t.lcm"
    source.write_text(OLD_ROBOT_STATE_LCM)
    subprocess.run([str(lcm_generate.lcm_gen_binary()), "--python", "--ppath", str(tmp_path), str(source)],
                   check=True, capture_output=True, timeout=30)
    spec = importlib.util.spec_from_file_location("old_robot_state_t", tmp_path / "sk8o_lcm" / "robot_state_t.py")
    old = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(old)
    before = old.robot_state_t()
    before.utime, before.battery_v, before.balancing, before.balance_mode = 1, 24.0, True, "balancing"
    with pytest.raises(ValueError):
        robot_state_t.decode(before.encode())
    now = robot_state_t()
    now.velocity_measured, now.yaw_rate_measured, now.odometry_valid = 4.0, -0.5, True
    with pytest.raises(ValueError):
        old.robot_state_t.decode(now.encode())
    back = robot_state_t.decode(now.encode())
    assert (back.velocity_measured, back.yaw_rate_measured, back.odometry_valid) == (4.0, -0.5, True)
