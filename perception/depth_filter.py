"""Speckle removal: drop small islands of depth that disagree with everything around them.

A shiny surface (the thesis' whiteboard) returns depth that jumps randomly from pixel to pixel,
while a real surface is smooth up to the sensor noise. In disparity (~ 1 / depth) the D455's
noise is about the same at every distance (depth error grows with distance squared), so
neighbouring pixels are compared there and one threshold fits near and far. Connected regions
of similar disparity smaller than ``max_speckle_px`` are set invalid (``cv2.filterSpeckles``,
the filter stereo pipelines use for the same artefact).
"""

from __future__ import annotations

import cv2
import numpy as np

# 1/16-pixel disparity of the D455 (fx 387 px, baseline 95 mm) per millimetre of depth.
DISPARITY_SCALE = 16.0 * 387.0 * 95.0


def remove_speckles(depth_mm: np.ndarray, max_speckle_px: int = 40, max_diff: int = 8) -> np.ndarray:
    """Copy of ``depth_mm`` (uint16, 0 = invalid) with small inconsistent regions set to 0.

    ``max_diff`` is in 1/16 px of disparity (the D455's noise is about 3 units between neighbours).
    """
    if depth_mm.dtype != np.uint16:
        raise TypeError(f"depth must be uint16 millimetres, got {depth_mm.dtype}")
    valid = depth_mm > 0
    disparity = np.zeros(depth_mm.shape, np.int16)
    np.divide(DISPARITY_SCALE, depth_mm, out=disparity, where=valid, casting="unsafe")
    disparity[valid & (disparity == 0)] = 1
    cv2.filterSpeckles(disparity, 0, max_speckle_px, max_diff)
    return np.where(disparity > 0, depth_mm, np.uint16(0))
