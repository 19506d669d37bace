"""What the Foxglove channels cost a recording: size per minute and the recorder's CPU, side by side.

The thesis scenario (missions/reach_goal.yaml in the lab, 640x480, SLAM) runs twice in lockstep with
the settings `sk8o sim` records with (one raw camera frame a second): once with the Foxglove channels
derived beside sk8o's messages (common/foxglove_channels.py: transforms, poses, markers, JPEG colour
at 5 Hz and raw depth at 1 Hz, calibration, the tree as text), once raw only (`--raw-only`). The decisions are
the same in both runs (the recording never feeds back), so the files differ only by the channels.

The recorder's CPU is the thread time spent in the writer (serialise, derive, compress, write), per
second of the run: at real time that is the share of one core a recorder process needs. Sizes per
minute are of the file (zstd-compressed chunks); "camera images" counts the derived images' message
bytes before compression.
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bus.config import BusConfig  # noqa: E402
from common.recording import McapRecordingWriter, read_messages  # noqa: E402
from sim.scenario import ScenarioConfig, run_scenario  # noqa: E402

MISSION = REPO / "missions" / "reach_goal.yaml"  # the lab and the thesis goal by default (thesis_lab)
GROWTH_GOAL_X = 2.0  # the Foxglove channels at most double the file


class TimedWriter:
    """Adds up the thread CPU time spent in the writer's methods (the recorder's work)."""

    def __init__(self) -> None:
        self.cpu_s = 0.0
        self._originals = {name: getattr(McapRecordingWriter, name) for name in ("write", "write_derived_only")}

    def __enter__(self) -> "TimedWriter":
        for name, original in self._originals.items():
            def timed(writer, *args, _original=original, **kwargs):
                started = time.thread_time()
                try:
                    return _original(writer, *args, **kwargs)
                finally:
                    self.cpu_s += time.thread_time() - started
            setattr(McapRecordingWriter, name, timed)
        return self

    def __exit__(self, *exc: object) -> None:
        for name, original in self._originals.items():
            setattr(McapRecordingWriter, name, original)


def run(path: Path, foxglove: bool) -> dict[str, float]:
    with TimedWriter() as timer:
        summary, runner = run_scenario(ScenarioConfig(
            str(MISSION), width=640, height=480, pose_source="slam", record=str(path), record_camera_every=15,
            foxglove=foxglove, bus=BusConfig.isolated(listen="tcp/127.0.0.1:0"), publish=False))
        runner.close()
    sizes: Counter[str] = Counter()
    for r in read_messages(path):
        sizes[r.topic] += len(r.data)
    minutes = summary.sim_time_s / 60.0
    camera = sum(v for k, v in sizes.items() if k.startswith("camera/"))
    previews = sum(v for k, v in sizes.items() if k.startswith("camera/") and k != "camera/rgbd")
    return {"result": summary.result == "succeeded", "sim_s": summary.sim_time_s,
            "preview_mb_per_min": previews / 1e6 / minutes,
            "mb_per_min": path.stat().st_size / 1e6 / minutes, "cpu_pct": 100.0 * timer.cpu_s / summary.sim_time_s,
            "camera_share": camera / max(sum(sizes.values()), 1), "channels": len(sizes),
            "messages": sum(1 for _ in read_messages(path))}


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="sk8o-recording-bench-") as tmp:
        print("thesis_lab at 640x480 with SLAM, lockstep, one raw camera frame a second; two runs")
        raw = run(Path(tmp) / "raw.mcap", foxglove=False)
        fox = run(Path(tmp) / "foxglove.mcap", foxglove=True)
    print(f"{'':<28} {'raw only':>12} {'with Foxglove':>14}")
    for key, label, fmt in (("sim_s", "run (sim s)", "{:.1f}"), ("channels", "channels", "{:.0f}"),
                            ("messages", "messages", "{:.0f}"), ("mb_per_min", "size (MB per minute)", "{:.1f}"),
                            ("camera_share", "camera share of bytes", "{:.0%}"),
                            ("preview_mb_per_min", "camera images (MB/min, raw)", "{:.1f}"),
                            ("cpu_pct", "recorder CPU (% of a core)", "{:.1f}")):
        print(f"{label:<28} {fmt.format(raw[key]):>12} {fmt.format(fox[key]):>14}")
    if not (raw["result"] and fox["result"]):
        print("warning: the mission did not succeed in both runs")
    growth = fox["mb_per_min"] / raw["mb_per_min"]
    print(f"recording {fox['mb_per_min']:.1f} MB/min with Foxglove vs {raw['mb_per_min']:.1f} raw ({growth:.2f}x, "
          f"goal <= {GROWTH_GOAL_X:.0f}x) | Foxglove channels +{fox['mb_per_min'] - raw['mb_per_min']:.1f} MB/min "
          f"| recorder CPU {fox['cpu_pct']:.1f} % vs {raw['cpu_pct']:.1f} % of a core")


if __name__ == "__main__":
    main()
