"""A small synthetic suite for the report tests: real PNGs, pictures in and out of the report folder.

It has what the page must handle: a picture already under the report folder, two pictures elsewhere
with the same basename, one picture shared by two runs, a missing picture and recording, a recording
path with a space and a '#', and names that need escaping.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from scenarios.report import write_report
from scenarios.results import ERROR, FAILED, PASSED, RunResult

TITLE = "nightly scenarios"
TOTAL_WALL_S = 21.0


@dataclass
class SyntheticReport:
    index: Path
    results: list[RunResult]
    out: Path
    inside: Path  # the picture already under out
    a: Path  # two pictures elsewhere with the same basename
    b: Path


def png(path: Path, value: int, size: tuple[int, int] = (8, 12)) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), np.full((*size, 3), value, np.uint8)):
        raise OSError(f"cv2 could not write {path}")
    return path


def summary(**extra: Any) -> dict[str, Any]:
    return {"result": "SUCCESS", "reason": "goal reached", "success": True, "sim_time_s": 20.5,
            "path_length_m": 3.25, "distance_to_goal_m": 0.1, "min_clearance_m": 0.31, "contacts": 0,
            "replans": 1, **extra}


def make_report(tmp_path: Path) -> SyntheticReport:
    out = tmp_path / "report"
    elsewhere = tmp_path / "runs"
    inside = png(out / "runs" / "inside.png", 10)
    a = png(elsewhere / "a" / "shot.png", 20)
    b = png(elsewhere / "b" / "shot.png", 30)
    rec_inside = out / "runs" / "crossing-1.mcap"
    rec_inside.write_bytes(b"mcap")
    rec_elsewhere = elsewhere / "crossing 2#.mcap"
    rec_elsewhere.write_bytes(b"mcap")
    results = [
        RunResult("crossing[seed=1]", "crossing", "crossing.yaml", {"seed": 1}, PASSED, summary=summary(),
                  recording=str(rec_inside), picture=str(inside), wall_s=10.0, worker="local"),
        RunResult("crossing[seed=2]", "crossing", "crossing.yaml", {"seed": 2}, FAILED,
                  failures=["contacts: 1 > 0 (box 'crate')", "distance_to_goal_m: 0.9 > 0.2"],
                  summary=summary(success=False, contacts=1, min_clearance_m=None), recording=str(rec_elsewhere),
                  picture=str(a), wall_s=11.0),
        RunResult("crossing[seed=3]", "crossing", "crossing.yaml", {"seed": 3}, PASSED, summary=summary(),
                  picture=str(b), wall_s=9.0),
        RunResult("crossing[seed=4]", "crossing", "crossing.yaml", {"seed": 4}, PASSED, summary=summary(),
                  picture=str(a), wall_s=9.5),
        RunResult("door <b>&</b>", "door & \"hall\"", "door.yaml", outcome=ERROR,
                  failures=["world 'nowhere' not found <script>alert(1)</script>"],
                  picture=str(tmp_path / "never-written.png"), recording=str(tmp_path / "gone.mcap"), wall_s=0.5),
    ]
    index = write_report(results, out, total_wall_s=TOTAL_WALL_S, title=TITLE)
    return SyntheticReport(index, results, out, inside, a, b)
