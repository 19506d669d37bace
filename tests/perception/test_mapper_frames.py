"""Mapper on synthetic frames: strides agree, poses are checked, localiser poses use the floor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_depth import T_world_camera_at, frame_of, render_depth

from common.camera import D455_640x480
from common.geometry import invert_transform
from common.gridmap import OCCUPIED, classify
from perception.floor import estimate_floor
from perception.mapping import Mapper, MapperConfig

INTR = D455_640x480.scaled(320, 240)
BOXES = [(3.0, -3.0, 0.0, 3.2, 3.0, 2.0), (1.5, 0.4, 0.0, 1.6, 0.5, 0.5)]


def occupied_after(stride: int, T) -> np.ndarray:
    mapper = Mapper(MapperConfig(stride=stride))
    frame = frame_of(render_depth(INTR, T, BOXES), INTR)
    for _ in range(3):
        mapper.integrate(frame, T)
    return classify(mapper.log_odds()) == OCCUPIED


def test_stride_two_maps_the_same_obstacles_as_stride_one() -> None:
    T = T_world_camera_at(0.0, 0.0, 0.45, 0.2, math.radians(10.0))
    full, half = occupied_after(1, T), occupied_after(2, T)
    assert full.sum() > 20
    assert (full & half).sum() >= 0.9 * full.sum()


def test_bad_pose_is_rejected_with_a_message() -> None:
    mapper = Mapper()
    frame = frame_of(render_depth(INTR, T_world_camera_at(0, 0, 0.45), BOXES), INTR)
    with pytest.raises(ValueError, match="4x4"):
        mapper.integrate(frame, np.eye(3))
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        mapper.integrate(frame, bad)


def test_localiser_pose_is_brought_into_the_floor_aligned_map() -> None:
    T_world_camera0 = T_world_camera_at(0.0, 0.0, 0.45, 0.0, math.radians(8.0))
    floor = estimate_floor(render_depth(INTR, T_world_camera0), INTR)
    mapper = Mapper(floor=floor)
    # A localiser reports poses relative to its first camera pose.
    T_world_camera1 = T_world_camera_at(0.5, 0.1, 0.45, 0.1, math.radians(8.0))
    T_cam0_cam1 = invert_transform(T_world_camera0) @ T_world_camera1
    T_map_camera1 = mapper.T_map_camera_from_world(T_cam0_cam1)
    assert T_map_camera1[:3, 3] == pytest.approx([0.5, 0.1, 0.45], abs=0.01)


def test_stage_timings_are_reported() -> None:
    mapper = Mapper()
    T = T_world_camera_at(0, 0, 0.45)
    timings = mapper.integrate(frame_of(render_depth(INTR, T, BOXES), INTR), T)
    assert set(timings) >= {"project_ms", "bin_ms", "update_ms", "total_ms"}
    assert mapper.stats.frames == 1 and mapper.stats.mean_ms()["total_ms"] > 0
