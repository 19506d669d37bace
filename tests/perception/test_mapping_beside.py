"""Mapping on a worker thread (the lockstep simulator's ``integrate_beside``) must build exactly the
grid a serial run builds, whatever the controls in between: a faster run may not map differently."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_depth import T_world_camera_at

from bus_schemas import sk8o_msgs_pb2 as m
from common.camera import D455_640x480
from common.geometry import invert_transform
from perception.core import PerceptionCore
from sim.render import Renderer
from sim.world import load_world

INTR = D455_640x480.scaled(320, 240)


def _drive(core: PerceptionCore) -> list[bytes]:
    """Frames along the lab with a clear, a pause and a reset between them; every grid message."""
    world = load_world("lab")
    renderer = Renderer(world, INTR, seed=3)
    T_map_world = invert_transform(world.T_world_map())
    grids = []
    for i in range(24):
        x, y, yaw = 1.0 + 0.12 * i, 3.0, 0.05 * i
        T_world_camera = T_world_camera_at(x, y, 0.45, yaw, math.radians(10.0))
        frame = renderer.render(T_world_camera, stamp_ns=i * 66_666_667)
        core.on_frame(frame, T_map_world @ T_world_camera)
        if i == 8:
            core.apply_control(m.PerceptionControl(action=m.PerceptionControl.CLEAR_REGION, centre_x_m=0.5,
                                                   centre_y_m=0.0, radius_m=0.6))
        if i == 12:
            core.apply_control(m.PerceptionControl(action=m.PerceptionControl.PAUSE_MAPPING, reason="test"))
        if i == 14:
            core.apply_control(m.PerceptionControl(action=m.PerceptionControl.RESUME_MAPPING))
        if i == 18:
            core.apply_control(m.PerceptionControl(action=m.PerceptionControl.RESET_MAP))
        if i % 3 == 0:
            grids.append(core.grid_message(i).SerializeToString())
    return grids


def test_mapping_beside_builds_the_serial_grid_bit_for_bit():
    serial, beside = PerceptionCore(), PerceptionCore(integrate_beside=True)
    serial_grids, beside_grids = _drive(serial), _drive(beside)
    assert len(set(serial_grids)) > 3  # the map changed along the drive
    assert beside_grids == serial_grids
    assert vars(beside.counters) == vars(serial.counters)
    np.testing.assert_array_equal(beside.mapper.log_odds(), serial.mapper.log_odds())


def test_an_integration_error_reaches_the_caller():
    core = PerceptionCore(integrate_beside=True)
    frame = Renderer(load_world("lab"), INTR, seed=0).render(T_world_camera_at(1.0, 3.0, 0.45, 0.0, 0.2))
    core.on_frame(frame, np.full((4, 4), np.nan))  # refused on the worker thread
    with pytest.raises(ValueError, match="finite 4x4"):
        core.grid_message(0)
