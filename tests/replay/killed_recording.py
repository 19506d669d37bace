"""Write a scripted mission recording and SIGKILL this process after a given tick (a crashed recorder).

Usage: python3 killed_recording.py MISSION OUT.mcap KILL_AT_TICK
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from debug.synthetic import Interval, ScriptedScenario, record_scripted_mission  # noqa: E402


def main() -> None:
    mission, out, kill_at = sys.argv[1], sys.argv[2], int(sys.argv[3])

    def on_tick(tick: int, writer) -> None:
        if tick % 15 == 0:
            writer.flush()  # the recorder flushes its open chunk about this often
        if tick == kill_at:
            os.kill(os.getpid(), signal.SIGKILL)

    record_scripted_mission(out, ScriptedScenario(
        mission, ["mapping_duration_s=1.5", "goal={x: 1.0, y: 5.5}"], camera_covered=Interval(12.0, 13.5),
        on_tick=on_tick))


if __name__ == "__main__":
    main()
