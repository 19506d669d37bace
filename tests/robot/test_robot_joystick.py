"""Joystick process: js_event records -> joystick_t on LCM; an unplugged pad releases the dead-man."""

from __future__ import annotations

import os

import numpy as np
import pytest

from bus_schemas.lcm_gen.sk8o_lcm import joystick_t
from robot.joystick import (
    JS_AXIS,
    JS_BUTTON,
    JS_EVENT,
    JS_INIT,
    JoystickError,
    JoystickMapping,
    JoystickReader,
    PadState,
    to_message,
)
from tests.robot.lcm_kit import LcmCollector, check_lcm_loopback, private_lcm_url


def events(*items: tuple[int, int, int]) -> bytes:
    """(type, number, value) triples as js_event bytes."""
    arr = np.zeros(len(items), JS_EVENT)
    for i, (kind, number, value) in enumerate(items):
        arr[i] = (i * 10, value, kind, number)
    return arr.tobytes()


def test_stick_up_is_forward_stick_left_is_turn_left_and_lb_is_the_deadman():
    state = PadState()
    state.apply(events((JS_AXIS | JS_INIT, 1, 0), (JS_BUTTON, 4, 1), (JS_AXIS, 1, -16384), (JS_AXIS, 3, -32768)))
    msg = to_message(state, JoystickMapping(), utime=1, seq=1)
    assert msg.deadman
    assert msg.velocity_axis == pytest.approx(0.5, abs=1e-4)
    assert msg.yaw_axis == pytest.approx(1.0)
    assert msg.num_buttons == 5 and msg.buttons[4] == 1


def test_a_partial_record_is_left_for_the_next_read():
    state = PadState()
    data = events((JS_BUTTON, 4, 1))
    state.apply(data[:5])
    assert state.buttons == {}
    state.apply(data)
    assert state.buttons == {4: 1}


def test_a_disconnected_pad_sends_a_released_deadman():
    state = PadState()
    state.apply(events((JS_BUTTON, 4, 1), (JS_AXIS, 1, -32767)))
    msg = to_message(state, JoystickMapping(), 1, 1, connected=False)
    assert not msg.deadman and msg.velocity_axis == 0.0


def test_bad_mapping_is_refused():
    with pytest.raises(JoystickError, match="deadman_button"):
        JoystickMapping(deadman_button=-1)


def test_reader_sends_the_pad_over_lcm_and_releases_on_unplug(tmp_path):
    url = private_lcm_url()
    check_lcm_loopback(url)
    device = tmp_path / "js0"
    os.mkfifo(device)
    writer = os.open(device, os.O_RDWR)  # a pad that is plugged in
    collector = LcmCollector(url, "SK8O_JOYSTICK", joystick_t.decode)
    reader = JoystickReader(device, url, rate_hz=50.0, reopen_s=5.0).start()
    try:
        os.write(writer, events((JS_BUTTON | JS_INIT, 4, 0), (JS_AXIS, 1, -32767), (JS_BUTTON, 4, 1)))
        t_held, held = collector.wait_for(lambda js: js.deadman)
        assert held.velocity_axis == pytest.approx(1.0)
        os.close(writer)  # unplugged
        writer = None
        _, released = collector.wait_for(lambda js: not js.deadman, after=t_held)
        assert released.velocity_axis == 0.0
    finally:
        if writer is not None:
            os.close(writer)
        reader.close()
        collector.close()
