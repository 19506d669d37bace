"""What a recording must say about the executive that ran, so that `sk8o rerun` can tick the same one.

A rerun builds a fresh executive from the mission file, the run's `--set` values, its control period and
the grid searches it planned with (A* may break equal-cost ties differently between numba and scipy).
Every writer of a mission's recording stores these under the MCAP metadata record "sk8o": the
simulator, `sk8o run --record`, and the recorder process of the process topologies
(`sk8o record --metadata`), so a rerun never needs them retyped, and a run with `--set` values never
reruns as a false divergence without them.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

__all__ = ["DEFAULT_TICK_RATE_HZ", "rerun_metadata", "metadata_arguments"]

DEFAULT_TICK_RATE_HZ = 15.0
"""The executive node's tick rate unless `--rate` says otherwise: the camera's frame rate."""


def rerun_metadata(mission: str | Path, overrides: Sequence[str], control_period_s: float,
                   planner_searches: str) -> dict[str, str]:
    """The "sk8o" metadata entries of a run of `mission` with `overrides`, ticked every `control_period_s`,
    planning with `planner_searches` (`skills.planning.kernels.implementation()` of the executive's process)."""
    return {"mission": str(Path(mission).resolve()), "overrides": json.dumps(list(overrides)),
            "control_period_s": repr(control_period_s), "planner_searches": planner_searches}


def metadata_arguments(metadata: dict[str, str]) -> list[str]:
    """`sk8o record` arguments that store `metadata` in the recording it writes."""
    return [argument for key, value in metadata.items() for argument in ("--metadata", f"{key}={value}")]
