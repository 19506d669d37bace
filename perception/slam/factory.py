"""Backends selectable by name, so configuration, not code, chooses the tracker."""

from __future__ import annotations

from typing import Any, Callable

from common.camera import Intrinsics
from perception.slam.types import Tracker


def _make_orb(intrinsics: Intrinsics, config: dict[str, Any]) -> Tracker:
    from perception.slam.orb_tracker import OrbTracker, OrbTrackerConfig

    return OrbTracker(intrinsics, OrbTrackerConfig.from_mapping(config))


def _make_orbslam3(intrinsics: Intrinsics, config: dict[str, Any]) -> Tracker:
    # Imported only here: the package is GPL-3 and optional.
    from perception.slam.orbslam3_backend import OrbSlam3Tracker

    return OrbSlam3Tracker(intrinsics, config)


BACKENDS: dict[str, Callable[[Intrinsics, dict[str, Any]], Tracker]] = {
    "orb": _make_orb,
    "orbslam3": _make_orbslam3,
}


def make_tracker(name: str, config: dict[str, Any] | None = None, *,
                 intrinsics: Intrinsics) -> Tracker:
    """Build the backend ``name`` ("orb" or "orbslam3") for a camera."""
    try:
        factory = BACKENDS[name]
    except KeyError:
        raise ValueError(f"unknown SLAM backend {name!r}; choose one of {sorted(BACKENDS)}") from None
    return factory(intrinsics, dict(config or {}))
