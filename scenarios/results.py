"""What one run of a scenario gives back: its summary, the expectations it failed, its files.

A RunResult is plain data (JSON-able with ``to_dict``) so it crosses process and machine boundaries
(a worker process, a Dask worker) unchanged; the recording and the picture travel beside it as bytes
when the run happened elsewhere (``scenarios/cluster.py``) and are written on the caller's disk.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

PASSED = "passed"
FAILED = "failed"  # the run happened and an expectation failed
ERROR = "error"  # the run could not happen (the file, world or stack refused); a failure too


@dataclass
class RunResult:
    run_id: str  # unique in a suite: "person_crossing[seed=1]"
    scenario: str  # the scenario's name
    file: str  # the scenario file it came from
    variation: dict[str, Any] = field(default_factory=dict)  # what `vary:` set for this run ({} when none)
    outcome: str = ERROR  # PASSED, FAILED or ERROR
    failures: list[str] = field(default_factory=list)  # one line per failed expectation (or the error)
    summary: dict[str, Any] = field(default_factory=dict)  # sim.scenario.Summary.to_dict()
    recording: str | None = None  # path of the MCAP on the caller's disk
    picture: str | None = None  # path of the run's PNG on the caller's disk
    wall_s: float = 0.0
    worker: str = ""  # where it ran: "local", "pid 1234", a Dask worker's address

    @property
    def passed(self) -> bool:
        return self.outcome == PASSED

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunResult:
        return cls(**data)
