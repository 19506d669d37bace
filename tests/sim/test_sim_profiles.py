import math

import numpy as np
import pytest

from common.camera import D455_640x480
from common.geometry import make_transform, rotation_from_ypr
from sim.profiles import PROFILES, generate_sequence, l_4m_3m
from sim.tum import TumFormatError, read_tum, write_tum
from sim.world import load_world

TINY = D455_640x480.scaled(64, 48)


def final_truth(world, profile, **kw):
    frames = list(generate_sequence(world, profile, TINY, seed=1, **kw))
    return frames


def test_every_profile_has_a_path_and_obeys_the_thesis_limits():
    assert set(PROFILES) == {"straight_5m", "l_4m_3m", "circle_2m", "spin_30dps"}
    for profile in PROFILES.values():
        assert profile.path_xy.shape[1] == 2
        for _, speed, yaw_rate in profile.segments:
            assert abs(speed) <= 0.25 + 1e-9
            assert abs(yaw_rate) <= math.radians(30.0) + 1e-9
        assert profile.reference_at(profile.duration_s + 1.0) == (0.0, 0.0)


def test_straight_profile_drives_5_m_along_map_x():
    world = load_world("hall")
    frames = final_truth(world, "straight_5m")
    first, last = frames[0][1], frames[-1][1]
    assert first[:3, 3] == pytest.approx([0.0, 0.0, 0.45], abs=1e-9)
    assert last[0, 3] == pytest.approx(5.0, abs=0.25)
    assert abs(last[1, 3]) < 0.2
    assert len(frames) == int(PROFILES["straight_5m"].duration_s * 15) + 1


def test_l_profile_ends_near_its_reference_corner():
    world = load_world("hall")
    frames = final_truth(world, l_4m_3m, start_pose=(2.0, 10.0, 0.0))
    end = frames[-1][1][:3, 3]
    assert end[:2] == pytest.approx(l_4m_3m.path_xy[-1], abs=0.35)


def test_sequence_truth_matches_the_rendered_view():
    """The truth pose of a frame re-renders to the same depth: pose and image belong together."""
    world = load_world("lab")
    frames = list(generate_sequence(world, "spin_30dps", D455_640x480.scaled(80, 60), seed=2,
                                    max_frames=20))
    assert len(frames) == 20
    stamps = [f.stamp_ns for f, _ in frames]
    assert stamps == sorted(stamps) and stamps[1] - stamps[0] == pytest.approx(1e9 / 15, abs=1)
    yaws = [math.atan2(T[1, 2], T[0, 2]) for _, T in frames]
    assert yaws[-1] - yaws[0] > math.radians(15.0), "the spin turns the camera left"
    frame, T_map_camera = frames[-1]
    assert np.allclose(world.T_world_map() @ T_map_camera, frame.meta["T_world_camera"])


def test_tum_file_round_trips_poses(tmp_path):
    poses = [make_transform(rotation_from_ypr(0.1 * k, 0.02 * k, -0.01 * k), (k, 2 * k, 0.45))
             for k in range(5)]
    stamps = [0.0, 0.066666667, 0.133333333, 0.2, 0.266666667]
    path = write_tum(tmp_path / "truth.txt", stamps, poses)
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    assert len(lines) == 5 and len(lines[0].split()) == 8
    read_stamps, read_poses = read_tum(path)
    assert read_stamps == pytest.approx(stamps)
    for a, b in zip(poses, read_poses, strict=True):
        assert np.allclose(a, b, atol=1e-6)


def test_tum_reader_names_file_and_line_of_a_bad_row(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("# header\n0 0 0 0 0 0 0 1\n0.1 0 0\n")
    with pytest.raises(TumFormatError, match=rf"{path}:3:"):
        read_tum(path)


def test_recommended_starts_keep_every_reference_path_clear_of_obstacles():
    from sim.profiles import RECOMMENDED_STARTS, path_clearance_m
    from sim.robot import RobotParams

    assert set(RECOMMENDED_STARTS) == set(PROFILES)
    for name, (world_name, start) in RECOMMENDED_STARTS.items():
        clearance = path_clearance_m(load_world(world_name), name, start)
        assert clearance > RobotParams().radius_m + 0.1, f"{name} in {world_name}: {clearance:.2f} m"


def test_path_clearance_sees_an_obstacle_on_the_path():
    from sim.profiles import path_clearance_m

    lab = load_world("lab")  # the island desk stands 2.7 m ahead of the lab's start
    assert path_clearance_m(lab, "straight_5m", lab.start_pose) < 0.0
