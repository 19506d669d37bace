"""Camera trajectories in the TUM RGB-D format, so any SLAM backend can be scored with evo.

One pose per line: ``timestamp tx ty tz qx qy qz qw`` (seconds, metres, unit quaternion with the
scalar last); ``#`` starts a comment line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from common.geometry import make_transform, quaternion_from_rotation, rotation_from_quaternion


class TumFormatError(ValueError):
    """A TUM trajectory line that is not eight numbers; the message names the file and line."""


def write_tum(path: str | Path, stamps_s: Sequence[float], T_list: Iterable[np.ndarray]) -> Path:
    """Write poses ``T_list`` (4x4, e.g. T_map_camera) with their stamps to ``path``."""
    path = Path(path)
    T_list = list(T_list)
    if len(stamps_s) != len(T_list):
        raise ValueError(f"{len(stamps_s)} stamps but {len(T_list)} poses")
    lines = ["# timestamp tx ty tz qx qy qz qw"]
    for stamp, T in zip(stamps_s, T_list, strict=True):
        T = np.asarray(T, dtype=float)
        qx, qy, qz, qw = quaternion_from_rotation(T[:3, :3])
        tx, ty, tz = T[:3, 3]
        lines.append(f"{float(stamp):.9f} {tx:.6f} {ty:.6f} {tz:.6f} {qx:.9f} {qy:.9f} {qz:.9f} {qw:.9f}")
    path.write_text("\n".join(lines) + "\n")
    return path


def read_tum(path: str | Path) -> tuple[np.ndarray, list[np.ndarray]]:
    """Stamps (seconds) and 4x4 poses from a TUM trajectory file."""
    path = Path(path)
    stamps: list[float] = []
    poses: list[np.ndarray] = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        fields = text.split()
        try:
            values = [float(v) for v in fields]
        except ValueError:
            values = []
        if len(values) != 8:
            raise TumFormatError(f"{path}:{number}: expected 8 numbers 't tx ty tz qx qy qz qw', "
                                 f"got '{text[:60]}'")
        t, tx, ty, tz, qx, qy, qz, qw = values
        stamps.append(t)
        poses.append(make_transform(rotation_from_quaternion(qx, qy, qz, qw), (tx, ty, tz)))
    return np.array(stamps), poses
