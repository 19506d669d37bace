"""The level-by-level ORB must be OpenCV's ORB exactly, for any thread count: a SLAM trajectory may
not depend on how many cores extracted its features."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from common.camera import D455_640x480
from perception.slam.features import OrbExtractor, OrbParams
from perception.slam.orb_levels import LevelwiseOrb, features_per_level
from sk8o.commands.slam_eval import sim_frames


@pytest.fixture(scope="module")
def lab_greys() -> list[np.ndarray]:
    """Rendered lab frames along a turning drive: textured walls, floor, edges, motion blur."""
    frames = sim_frames("lab", "circle_2m", width=640, max_frames=40)
    return [cv2.cvtColor(colour, cv2.COLOR_RGB2GRAY) for colour, *_ in frames[::13]]


def _opencv(grey: np.ndarray, p: OrbParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    orb = cv2.ORB.create(nfeatures=p.n_features, scaleFactor=p.scale_factor, nlevels=p.n_levels,
                         fastThreshold=p.fast_threshold)
    keypoints, descriptors = orb.detectAndCompute(grey, None)
    uv = np.asarray(cv2.KeyPoint.convert(keypoints), np.float32).reshape(-1, 2)
    return uv, np.array([k.octave for k in keypoints], np.int32), descriptors


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_levelwise_orb_is_bit_identical_to_opencvs_single_call(lab_greys, threads):
    p = OrbParams()
    levelwise = LevelwiseOrb(p.n_features, p.scale_factor, p.n_levels, p.fast_threshold, threads=threads)
    images = [*lab_greys, cv2.resize(lab_greys[0], (320, 240), interpolation=cv2.INTER_AREA)]
    for grey in images:
        uv, octave, descriptors = levelwise.detect_and_compute(grey)
        want_uv, want_octave, want_descriptors = _opencv(grey, p)
        assert uv.shape[0] > 500
        np.testing.assert_array_equal(uv, want_uv)  # same points, same order, to the float32 bit
        np.testing.assert_array_equal(octave, want_octave)
        np.testing.assert_array_equal(descriptors, want_descriptors)
    levelwise.close()


def test_a_featureless_image_gives_no_keypoints_not_an_error():
    p = OrbParams()
    levelwise = LevelwiseOrb(p.n_features, p.scale_factor, p.n_levels, p.fast_threshold, threads=2)
    uv, octave, descriptors = levelwise.detect_and_compute(np.full((480, 640), 128, np.uint8))
    assert uv.shape == (0, 2) and octave.shape == (0,) and descriptors.shape == (0, 32)
    features = OrbExtractor(D455_640x480, p).extract(np.zeros((480, 640), np.uint8), np.full((480, 640), 2.0))
    assert features.count == 0


def test_features_per_level_are_opencvs_split():
    # OpenCV's ORB puts these counts on the levels of the thesis' settings (2000, 1.2, 8).
    assert features_per_level(2000, 1.2, 8) == [434, 362, 302, 251, 209, 175, 145, 122]
    assert sum(features_per_level(500, 1.5, 4)) == 500
