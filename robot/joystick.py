"""The hand controller (Xbox pad on Linux's joystick interface, /dev/input/js*) -> LCM `joystick_t`.

The robot's joystick process: it reads js_event records, keeps the pad's current axes and buttons,
and sends `joystick_t` on LCM at ``rate_hz`` and at once on every change of the dead-man button. The
bridge turns that into `cmd/manual`. When the pad is unplugged or its device cannot be read, it sends
a released dead-man (so the arbiter holds still and hands back) and keeps trying to reopen the device.

Default mapping (xpad driver): left stick up = forward, right stick left = turn left, LB = dead-man.
"""

from __future__ import annotations

import argparse
import logging
import os
import select
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bus_schemas.lcm_gen.sk8o_lcm import joystick_t
from common.clock import WallClock

log = logging.getLogger("sk8o.robot.joystick")

# struct js_event { __u32 time_ms; __s16 value; __u8 type; __u8 number; } (linux/joystick.h)
JS_EVENT = np.dtype([("time_ms", "<u4"), ("value", "<i2"), ("type", "u1"), ("number", "u1")])
JS_BUTTON, JS_AXIS, JS_INIT = 0x01, 0x02, 0x80
AXIS_FULL = 32767.0
MAX_BUTTONS = 32


class JoystickError(RuntimeError):
    """The joystick device or mapping cannot be used."""


@dataclass(frozen=True)
class JoystickMapping:
    """Which axis and button mean what; ``invert_*`` flips an axis so forward and left are positive."""

    velocity_axis: int = 1
    invert_velocity: bool = True  # the stick's "up" reads negative
    yaw_axis: int = 3
    invert_yaw: bool = True  # the stick's "left" reads negative
    deadman_button: int = 4

    def __post_init__(self) -> None:
        for name in ("velocity_axis", "yaw_axis", "deadman_button"):
            value = getattr(self, name)
            if not (isinstance(value, int) and 0 <= value < 64):
                raise JoystickError(f"{name} must be an index 0..63, got {value!r}")


@dataclass
class PadState:
    """The pad as the events so far describe it (axes -1..1, buttons 0/1)."""

    axes: dict[int, float] = field(default_factory=dict)
    buttons: dict[int, int] = field(default_factory=dict)

    def apply(self, data: bytes) -> None:
        """Fold whole js_event records into the state (init events included: they report the start state)."""
        n = len(data) // JS_EVENT.itemsize
        events = np.frombuffer(data[: n * JS_EVENT.itemsize], JS_EVENT)
        kind = events["type"] & (0xFF ^ JS_INIT)
        for number, value in zip(events["number"][kind == JS_AXIS], events["value"][kind == JS_AXIS], strict=True):
            self.axes[int(number)] = max(-1.0, float(value) / AXIS_FULL)
        for number, value in zip(events["number"][kind == JS_BUTTON], events["value"][kind == JS_BUTTON], strict=True):
            self.buttons[int(number)] = int(value != 0)


def to_message(state: PadState, mapping: JoystickMapping, utime: int, seq: int, connected: bool = True) -> joystick_t:
    """The LCM message of the pad now; a disconnected pad is a released dead-man with centred sticks."""
    msg = joystick_t()
    msg.utime, msg.seq = int(utime), int(seq) & 0x7FFFFFFF
    if connected:
        v = state.axes.get(mapping.velocity_axis, 0.0)
        w = state.axes.get(mapping.yaw_axis, 0.0)
        msg.velocity_axis = -v if mapping.invert_velocity else v
        msg.yaw_axis = -w if mapping.invert_yaw else w
        msg.deadman = bool(state.buttons.get(mapping.deadman_button, 0))
        count = min(MAX_BUTTONS, max(state.buttons, default=-1) + 1)
        msg.buttons = [state.buttons.get(i, 0) for i in range(count)]
        msg.num_buttons = count
    else:
        msg.velocity_axis = msg.yaw_axis = 0.0
        msg.deadman = False
        msg.buttons, msg.num_buttons = [], 0
    return msg


class JoystickReader:
    """Reads one joystick device on a thread and sends `joystick_t` over LCM."""

    def __init__(self, device: str | Path, lcm_url: str, channel: str = "SK8O_JOYSTICK",
                 mapping: JoystickMapping | None = None, rate_hz: float = 20.0, reopen_s: float = 0.5) -> None:
        if not 1.0 <= rate_hz <= 200.0:
            raise JoystickError(f"rate_hz must be in [1, 200], got {rate_hz}")
        from robot.bridge import open_lcm

        self.device = Path(device)
        self.channel = channel
        self.mapping = mapping or JoystickMapping()
        self.period_s = 1.0 / rate_hz
        self.reopen_s = reopen_s
        self.lc = open_lcm(lcm_url)
        self.clock = WallClock()
        self.state = PadState()
        self.connected = False
        self.sent = 0
        self._seq = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="joystick", daemon=True)

    def start(self) -> "JoystickReader":
        self._thread.start()
        return self

    def _send(self) -> None:
        self._seq += 1
        msg = to_message(self.state, self.mapping, self.clock.now_ns() // 1000, self._seq, self.connected)
        self.lc.publish(self.channel, msg.encode())
        self.sent += 1

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                fd = os.open(self.device, os.O_RDONLY | os.O_NONBLOCK)
            except OSError as exc:
                if self.connected or self.sent == 0:
                    log.error("joystick %s cannot be opened: %s; sending a released dead-man", self.device, exc)
                self.connected = False
                self._send()
                self._stop.wait(self.reopen_s)
                continue
            self.connected = True
            self.state = PadState()
            log.info("joystick %s open", self.device)
            try:
                self._read(fd)
            finally:
                os.close(fd)
            self.connected = False
            self._send()  # unplugged: released dead-man at once
            log.error("joystick %s gone; sending a released dead-man until it is back", self.device)
            self._stop.wait(self.reopen_s)

    def _read(self, fd: int) -> None:
        next_send = time.monotonic()
        pending = b""
        while not self._stop.is_set():
            ready, _, _ = select.select([fd], [], [], max(0.0, next_send - time.monotonic()))
            if ready:
                try:
                    data = os.read(fd, 64 * JS_EVENT.itemsize)
                except BlockingIOError:
                    data = None
                except OSError:
                    return
                if data == b"":
                    return  # end of file: device removed (or the writer of a pipe closed it)
                if data:
                    pending += data
                    whole = len(pending) - len(pending) % JS_EVENT.itemsize
                    deadman_before = self.state.buttons.get(self.mapping.deadman_button, 0)
                    self.state.apply(pending[:whole])
                    pending = pending[whole:]
                    if self.state.buttons.get(self.mapping.deadman_button, 0) != deadman_before:
                        self._send()
                        next_send = time.monotonic() + self.period_s
            if time.monotonic() >= next_send:
                self._send()
                next_send += self.period_s

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)


def main(argv: list[str] | None = None) -> int:
    """`python3 -m robot.joystick --device /dev/input/js0`: the pad onto LCM until Ctrl-C."""
    from robot.bridge import DEFAULT_LCM_URL, BridgeError

    parser = argparse.ArgumentParser(description="Send the Xbox pad as LCM joystick_t messages.")
    parser.add_argument("--device", default="/dev/input/js0")
    parser.add_argument("--lcm-url", default=DEFAULT_LCM_URL)
    parser.add_argument("--channel", default="SK8O_JOYSTICK")
    parser.add_argument("--rate", type=float, default=20.0, help="messages per second (default 20)")
    parser.add_argument("--velocity-axis", type=int, default=1)
    parser.add_argument("--yaw-axis", type=int, default=3)
    parser.add_argument("--deadman-button", type=int, default=4, help="held = stick drives (default 4, LB)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        mapping = JoystickMapping(args.velocity_axis, True, args.yaw_axis, True, args.deadman_button)
        reader = JoystickReader(args.device, args.lcm_url, args.channel, mapping, args.rate).start()
    except (JoystickError, BridgeError) as exc:
        print(f"joystick: {exc}", file=sys.stderr)
        return 2
    from bus.node import install_signal_handlers

    stop = threading.Event()
    install_signal_handlers(stop)
    try:
        while not stop.wait(0.2):
            pass
    finally:
        reader.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
