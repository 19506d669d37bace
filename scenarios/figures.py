"""The key figures of a run's summary, and how the reports show them.

The JUnit file and the HTML page show the same figures in the same way, so a number read in CI's
test view matches the one on the page; a figure the summary lacks (an ERROR run has no summary, an
older simulator has fewer keys) or holds as None (not finite) is shown as "-".
"""

from __future__ import annotations

from typing import Any

MISSING = "-"

# (summary key, label) in the order the reports list them.
KEY_FIGURES: tuple[tuple[str, str], ...] = (
    ("result", "result"),
    ("reason", "reason"),
    ("success", "success"),
    ("sim_time_s", "sim time (s)"),
    ("wall_time_s", "wall time (s)"),
    ("path_length_m", "path length (m)"),
    ("distance_to_goal_m", "distance to goal (m)"),
    ("min_clearance_m", "min clearance (m)"),
    ("contacts", "contacts"),
    ("replans", "replans"),
    ("time_tracking_lost_s", "tracking lost (s)"),
    ("time_rate_paused_s", "rate paused (s)"),
    ("safety_violations", "safety violations"),
)


def show(value: Any) -> str:
    """One value as text: floats to 3 decimals (like Summary.to_dict rounds), lists by their length."""
    if value is None:
        return MISSING
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3f}"
    if isinstance(value, (list, tuple)):
        return str(len(value))
    return str(value)


def figure(summary: dict[str, Any], key: str) -> str:
    """The summary's ``key`` as text, "-" when it is missing or None."""
    return show(summary.get(key))


def variation_text(variation: dict[str, Any]) -> str:
    """``{"seed": 1, "speed": 0.5}`` as "seed=1, speed=0.5" ("-" for a run without variations)."""
    return ", ".join(f"{k}={v}" for k, v in variation.items()) or MISSING
