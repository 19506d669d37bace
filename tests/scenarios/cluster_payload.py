"""What the cluster tests run on their Dask workers: a stand-in for a scenario run, with real files.

It lives in an importable module (not the test file) because the workers unpickle ``execute`` and
the specs by reference. Each run writes a small fake recording and a real PNG whose bytes and pixel
value follow from its run id, so the caller can check what arrived; ``action`` picks how it ends.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from scenarios.results import FAILED, PASSED, RunResult

MEET_TIMEOUT_S = 10.0


@dataclass(frozen=True)
class PayloadSpec:
    run_id: str
    action: str = "pass"  # "pass", "fail", "raise", or "meet" (run only while `peer` runs too)
    peer: str = ""  # for "meet": the run id of the other half of the pair
    token: str = ""  # makes the meeting's event names unique to one test
    recording_name: str = ""  # the recording's basename on the worker (default: "<run_id>.mcap")
    scenario: str = "payload"
    file: str = "payload.yaml"
    variation: dict[str, Any] = field(default_factory=dict)


def recording_bytes(spec: PayloadSpec) -> bytes:
    return f"fake recording of {spec.run_id}\n".encode() + bytes(range(256))


def picture_value(spec: PayloadSpec) -> int:
    return zlib.crc32(spec.run_id.encode()) % 256


def _meet(spec: PayloadSpec) -> None:
    """Announce this run and wait until its peer runs: with one thread per worker, that takes both workers."""
    from distributed import Event

    Event(f"{spec.token}-started-{spec.run_id}").set()
    if not Event(f"{spec.token}-started-{spec.peer}").wait(timeout=MEET_TIMEOUT_S):
        raise TimeoutError(f"{spec.run_id}: {spec.peer} did not run at the same time within {MEET_TIMEOUT_S} s")


def execute(spec: PayloadSpec, tmpdir: Path) -> RunResult:
    if spec.action == "raise":
        raise ValueError(f"world of {spec.run_id} refused\nsecond line of the message")
    if spec.action == "meet":
        _meet(spec)
    recording = tmpdir / (spec.recording_name or f"{spec.run_id}.mcap")
    recording.write_bytes(recording_bytes(spec))
    picture = tmpdir / f"{spec.run_id}.png"
    if not cv2.imwrite(str(picture), np.full((4, 6, 3), picture_value(spec), np.uint8)):
        raise OSError(f"cv2 could not write {picture}")
    failed = spec.action == "fail"
    return RunResult(run_id=spec.run_id, scenario=spec.scenario, file=spec.file, variation=dict(spec.variation),
                     outcome=FAILED if failed else PASSED,
                     failures=["reach_goal: 0.80 m from the goal (limit 0.20 m)"] if failed else [],
                     summary={"result": "SUCCESS" if not failed else "FAILURE", "sim_time_s": 1.5},
                     recording=str(recording), picture=str(picture), wall_s=0.01)
