"""LCM helpers for the robot tests: a private multicast port per test and a collecting subscriber."""

from __future__ import annotations

import select
import threading
import time
from typing import Callable

import lcm

from bus_schemas.lcm_gen.sk8o_lcm import motion_ref_t
from bus_schemas.lcm_link import private_lcm_url  # noqa: F401 - the robot tests' own link


def check_lcm_loopback(url: str) -> None:
    """Fail with the fix when multicast cannot loop back on this machine."""
    a, b = lcm.LCM(url), lcm.LCM(url)
    got = []
    b.subscribe("PROBE", lambda ch, data: got.append(data))
    a.publish("PROBE", b"x")
    if select.select([b.fileno()], [], [], 2.0)[0]:
        b.handle()
    if not got:
        raise AssertionError("LCM multicast does not loop back here: run 'ip route add 239.0.0.0/8 dev lo' "
                             "(as .ci/run does)")


class LcmCollector:
    """An independent LCM subscriber: decodes one channel, keeps (monotonic arrival time, message)."""

    def __init__(self, url: str, channel: str, decode: Callable[[bytes], object] = motion_ref_t.decode) -> None:
        self.lc = lcm.LCM(url)
        self.decode = decode
        self.items: list[tuple[float, object]] = []
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self.lc.subscribe(channel, self._on)
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _on(self, channel: str, data: bytes) -> None:
        with self._cond:
            self.items.append((time.monotonic(), self.decode(data)))
            self._cond.notify_all()

    def _loop(self) -> None:
        while not self._stop.is_set():
            self.lc.handle_timeout(20)

    def wait_for(self, predicate: Callable[[object], bool], timeout_s: float = 10.0, after: float = 0.0):
        """The first (time, message) arriving after monotonic time ``after`` that satisfies ``predicate``."""
        deadline = time.monotonic() + timeout_s

        def find():
            return next(((t, msg) for t, msg in self.items if t >= after and predicate(msg)), None)

        with self._cond:
            while (hit := find()) is None:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise AssertionError(f"no matching LCM message within {timeout_s} s "
                                         f"({len(self.items)} received)")
                self._cond.wait(remaining)
            return hit

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
