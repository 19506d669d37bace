"""OpenCV's ORB, one pyramid level at a time, so the levels can run on two cores.

``cv2.ORB.detectAndCompute`` runs on one thread whatever ``cv2.setNumThreads`` says, and at 640x480
with 2000 features it is half of a SLAM frame. Its levels are independent once the pyramid is built:
each one is FAST, Harris, the best N of the level, orientation and descriptors on that level's image.
So this builds the same pyramid (each level resized from the one above, INTER_LINEAR_EXACT, sizes
rounded as OpenCV rounds them), runs a one-level ORB per level with OpenCV's share of the features,
and scales the points back in float32 as OpenCV does. The result is bit-identical to the single call:
same keypoints, same order, same descriptors (tests/perception/test_orb_levels.py), so the thread
count never changes a trajectory.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np


def features_per_level(n_features: int, scale_factor: float, n_levels: int) -> list[int]:
    """OpenCV's split of ``n_features`` over the levels (geometric in 1/scale_factor, in float32, the
    last level taking what is left)."""
    factor = np.float32(1.0 / scale_factor)
    desired = np.float32(n_features * (1.0 - factor) / (1.0 - np.float32(factor ** n_levels)))
    counts: list[int] = []
    for _ in range(n_levels - 1):
        counts.append(int(np.rint(desired)))
        desired = np.float32(desired * factor)
    counts.append(max(n_features - sum(counts), 0))
    return counts


class LevelwiseOrb:
    """ORB keypoints (pixel coordinates, octave) and descriptors of a grey image, levels in parallel.

    ``threads`` is how many levels run at once (1: on the calling thread only). The levels are shared
    out so each thread has about the same number of pixels.
    """

    def __init__(self, n_features: int, scale_factor: float, n_levels: int, fast_threshold: int,
                 threads: int = 2) -> None:
        self.scale_factor = scale_factor
        self.n_levels = n_levels
        self._orbs = [cv2.ORB.create(nfeatures=n, scaleFactor=scale_factor, nlevels=1,
                                     fastThreshold=fast_threshold) if n > 0 else None
                      for n in features_per_level(n_features, scale_factor, n_levels)]
        self._scales = [np.float32(np.float32(scale_factor) ** level) for level in range(n_levels)]
        self._groups = _balanced_groups([1.0 / float(s) ** 2 for s in self._scales], max(1, threads))
        self._pool = ThreadPoolExecutor(len(self._groups) - 1, thread_name_prefix="orb-level") \
            if len(self._groups) > 1 else None

    def detect_and_compute(self, grey: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(uv_px float32 (N, 2), octave int32 (N,), descriptors uint8 (N, 32)), level by level."""
        pyramid = self._pyramid(grey)
        futures = [self._pool.submit(self._levels, pyramid, group) for group in self._groups[1:]] \
            if self._pool is not None else []
        results = dict(self._levels(pyramid, self._groups[0]))
        for future in futures:
            results.update(future.result())
        uv, octave, descriptors = zip(*(results[level] for level in range(self.n_levels)), strict=True)
        return np.concatenate(uv), np.concatenate(octave), np.concatenate(descriptors)

    def _pyramid(self, grey: np.ndarray) -> list[np.ndarray]:
        levels = [grey]
        h, w = grey.shape[:2]
        for level in range(1, self.n_levels):
            s = self._scales[level]
            size = (int(np.rint(np.float32(w) / s)), int(np.rint(np.float32(h) / s)))
            levels.append(cv2.resize(levels[-1], size, interpolation=cv2.INTER_LINEAR_EXACT))
        return levels

    def _levels(self, pyramid: list[np.ndarray], group: list[int]
                ) -> list[tuple[int, tuple[np.ndarray, np.ndarray, np.ndarray]]]:
        out: list[tuple[int, tuple[np.ndarray, np.ndarray, np.ndarray]]] = []
        for level in group:
            orb = self._orbs[level]
            keypoints, descriptors = orb.detectAndCompute(pyramid[level], None) if orb is not None else ((), None)
            if descriptors is None or len(keypoints) == 0:
                out.append((level, (np.zeros((0, 2), np.float32), np.zeros(0, np.int32),
                                    np.zeros((0, 32), np.uint8))))
                continue
            uv = np.asarray(cv2.KeyPoint.convert(keypoints), dtype=np.float32).reshape(-1, 2)
            if level:
                uv = uv * self._scales[level]
            out.append((level, (uv, np.full(len(keypoints), level, np.int32), descriptors)))
        return out

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False)


def _balanced_groups(costs: list[float], threads: int) -> list[list[int]]:
    """Levels shared among ``threads`` groups, largest first onto the least loaded (LPT)."""
    groups: list[list[int]] = [[] for _ in range(min(threads, len(costs)))]
    load = [0.0] * len(groups)
    for level in sorted(range(len(costs)), key=lambda i: -costs[i]):
        g = load.index(min(load))
        groups[g].append(level)
        load[g] += costs[level]
    return [sorted(g) for g in groups if g]
