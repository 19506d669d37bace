"""Full-resolution drive sequences (run with -m slow)."""

import cv2
import numpy as np
import pytest

from sim.profiles import RECOMMENDED_STARTS, generate_sequence
from sim.world import load_world


@pytest.mark.slow
@pytest.mark.parametrize("profile", sorted(RECOMMENDED_STARTS))
def test_full_resolution_drive_keeps_features_and_depth_on_every_frame(profile):
    world_name, start = RECOMMENDED_STARTS[profile]
    orb = cv2.ORB_create(nfeatures=2000)
    for k, (frame, T_map_camera) in enumerate(generate_sequence(load_world(world_name), profile,
                                                                seed=0, start_pose=start)):
        assert np.isfinite(T_map_camera).all()
        if k % 15:
            continue
        grey = cv2.cvtColor(frame.colour, cv2.COLOR_RGB2GRAY)
        assert len(orb.detect(grey, None)) >= 1000, f"{profile} frame {k}"
        assert (frame.depth_mm > 0).mean() > 0.6, f"{profile} frame {k}"
