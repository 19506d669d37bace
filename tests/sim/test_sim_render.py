import math
import textwrap

import cv2
import numpy as np
import pytest

from common.camera import D455_640x480
from common.geometry import R_BODY_OPTICAL, make_transform, rot_y, rot_z
from sim.render import NoiseModel, Renderer
from sim.render_view import camera_pose_at
from sim.world import load_world

SMALL = D455_640x480.scaled(160, 120)


def level_camera(x, y, z, yaw_deg=0.0, pitch_deg=0.0):
    """T_world_camera of a camera at (x, y, z) looking along yaw, pitched down by pitch_deg."""
    R = rot_z(math.radians(yaw_deg)) @ rot_y(math.radians(pitch_deg)) @ R_BODY_OPTICAL
    return make_transform(R, (x, y, z))


def world_file(tmp_path, body):
    path = tmp_path / "room.yaml"
    path.write_text(textwrap.dedent("""\
        size_m: [6, 6]
        start: {x: 1, y: 3}
        walls:
          - {points: [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]], height_m: 2.6}
        """) + textwrap.dedent(body))
    return load_world(path)


def centre(img, half=5):
    h, w = img.shape[:2]
    return img[h // 2 - half:h // 2 + half + 1, w // 2 - half:w // 2 + half + 1]


def test_wall_depth_at_known_distance_is_right_within_noise_model():
    renderer = Renderer(load_world("empty"), SMALL, seed=3)
    T = level_camera(1.0, 3.0, 1.0)  # east wall x = 6: 5 m straight ahead
    frame = renderer.render(T, stamp_ns=1)
    z = centre(frame.depth_mm, 8).astype(float) / 1000.0
    z = z[z > 0]
    sigma = NoiseModel().depth_sigma_k_per_m * 5.0 ** 2
    assert z.size > 250
    assert np.median(z) == pytest.approx(5.0, abs=sigma / 3)
    assert 0.7 * sigma < z.std() < 1.3 * sigma
    assert np.allclose(centre(renderer.true_depth_m(T), 8), 5.0, atol=1e-4)


def test_depth_noise_grows_with_square_of_distance():
    renderer = Renderer(load_world("empty"), SMALL, seed=3)
    near = centre(renderer.render(level_camera(4.0, 3.0, 1.0), stamp_ns=2).depth_mm, 8)
    far = centre(renderer.render(level_camera(1.0, 3.0, 1.0), stamp_ns=2).depth_mm, 8)
    ratio = far[far > 0].std() / near[near > 0].std()
    assert ratio == pytest.approx((5.0 / 2.0) ** 2, rel=0.3)


def test_box_in_front_occludes_the_wall_behind_it(tmp_path):
    world = world_file(tmp_path, """\
        boxes:
          - {name: crate, centre: [3.0, 3.0], size: [0.5, 1.0], height_m: 0.8}
        """)
    renderer = Renderer(world, SMALL, seed=0)
    T = level_camera(1.0, 3.0, 0.45)
    depth = renderer.true_depth_m(T)
    assert np.allclose(centre(depth, 4), 1.75, atol=1e-4), "front face of the crate at x = 2.75"
    row = int(round(SMALL.cy - (2.0 - 0.45) / 5.0 * SMALL.fy))  # wall point 2 m high
    assert depth[row, SMALL.width // 2] == pytest.approx(5.0, abs=1e-3), "the wall shows above the crate"
    frame = renderer.render(T)
    assert np.median(centre(frame.depth_mm, 4)) == pytest.approx(1750, abs=30)


def test_shiny_patch_gives_invalid_or_too_far_depth(tmp_path):
    world = world_file(tmp_path, """\
        shiny:
          - {name: whiteboard, from: [6, 2], to: [6, 4], z_min_m: 0.6, z_max_m: 1.8}
        """)
    renderer = Renderer(world, SMALL, seed=0)
    T = level_camera(1.0, 3.0, 1.2)
    patch = centre(renderer.render(T).depth_mm, 8).astype(float) / 1000.0
    assert (patch == 0).mean() > 0.4
    valid = patch[patch > 0]
    assert valid.size > 0 and (valid > 5.0 * 1.15).all(), "reflections look farther than the wall"
    plain = renderer.render(level_camera(1.0, 3.0, 1.2, yaw_deg=-90.0)).depth_mm  # south wall, 3 m
    assert (centre(plain, 8) > 0).mean() > 0.95


def test_orb_finds_at_least_1000_features_on_a_typical_view():
    world = load_world("lab")
    frame = Renderer(world, seed=0).render(camera_pose_at(*world.start_pose))
    grey = cv2.cvtColor(frame.colour, cv2.COLOR_RGB2GRAY)
    keypoints = cv2.ORB_create(nfeatures=2000).detect(grey, None)
    assert len(keypoints) >= 1000


def test_orb_finds_features_on_textured_walls_alone():
    frame = Renderer(load_world("empty"), seed=0).render(level_camera(2.0, 2.0, 1.3, yaw_deg=-135.0))
    grey = cv2.cvtColor(frame.colour, cv2.COLOR_RGB2GRAY)
    assert len(cv2.ORB_create(nfeatures=2000).detect(grey, None)) >= 1000


def test_same_seed_pose_and_stamp_give_byte_identical_frames():
    world = load_world("lab")
    T = camera_pose_at(2.0, 2.5, 0.4)
    a = Renderer(world, SMALL, seed=9).render(T, angular_rate_rps=0.4, stamp_ns=123)
    renderer = Renderer(world, SMALL, seed=9)
    renderer.render(camera_pose_at(5.0, 1.0, 2.0), stamp_ns=7)  # an unrelated frame in between
    b = renderer.render(T, angular_rate_rps=0.4, stamp_ns=123)
    assert a.colour.tobytes() == b.colour.tobytes()
    assert a.depth_mm.tobytes() == b.depth_mm.tobytes()
    c = renderer.render(T, angular_rate_rps=0.4, stamp_ns=124)
    assert c.depth_mm.tobytes() != b.depth_mm.tobytes(), "noise changes from frame to frame"
    d = Renderer(world, SMALL, seed=10).render(T, angular_rate_rps=0.4, stamp_ns=123)
    assert d.depth_mm.tobytes() != b.depth_mm.tobytes()


def test_depth_outside_04_to_10_m_is_invalid():
    hall = Renderer(load_world("hall"), SMALL, seed=0)
    T = level_camera(2.0, 10.0, 2.5)  # east wall 18 m away, above every crate
    assert np.allclose(centre(hall.true_depth_m(T), 3), 18.0, atol=1e-3)
    assert (centre(hall.render(T).depth_mm, 3) == 0).all()
    empty = Renderer(load_world("empty"), SMALL, seed=0)
    close = empty.render(level_camera(5.7, 3.0, 1.0))  # 0.3 m from the east wall
    assert (centre(close.depth_mm, 10) == 0).all()


def test_motion_blur_grows_with_angular_rate():
    world = load_world("lab")
    renderer = Renderer(world, D455_640x480.scaled(320, 240), seed=0)
    T = camera_pose_at(*world.start_pose)

    def sharpness(rate):
        grey = cv2.cvtColor(renderer.render(T, angular_rate_rps=rate).colour, cv2.COLOR_RGB2GRAY)
        return cv2.Laplacian(grey, cv2.CV_32F).var()

    still, slow, fast = sharpness(0.0), sharpness(0.5), sharpness(1.5)
    assert still > slow > fast
    assert fast < 0.5 * still


def test_frames_have_the_requested_resolution_and_types():
    intr = D455_640x480.scaled(320, 240)
    frame = Renderer(load_world("corridor"), intr, seed=0).render(camera_pose_at(1.0, 1.0, 0.0), stamp_ns=5)
    assert frame.colour.shape == (240, 320, 3) and frame.colour.dtype == np.uint8
    assert frame.depth_mm.shape == (240, 320) and frame.depth_mm.dtype == np.uint16
    assert frame.intrinsics == intr and frame.stamp_ns == 5
    assert (frame.depth_mm > 0).mean() > 0.8


def test_thin_chair_legs_appear_in_depth():
    world = load_world("cluttered")
    leg = next(c for c in world.cylinders if c.name == "chair_1_leg0")
    renderer = Renderer(world, seed=0)
    cx, cy = leg.centre_xy
    T = level_camera(cx - 1.5, cy, 0.2)
    depth = renderer.true_depth_m(T)
    # The leg (4 cm at 1.5 m, about 10 px wide) sits in the middle of the image.
    row = depth[240, 300:340]
    assert np.nanmin(row) == pytest.approx(1.5 - leg.radius_m, abs=0.01)


def test_blocked_route_blockage_is_hidden_at_start_and_seen_after_turning_north():
    world = load_world("blocked_route")
    renderer = Renderer(world, D455_640x480.scaled(320, 240), seed=0)
    at_start = renderer.visible_surfaces(camera_pose_at(*world.start_pose))
    assert "blockage" not in at_start and "divider_mid" in at_start
    x, y, _ = world.start_pose
    turned = renderer.visible_surfaces(camera_pose_at(x, y, math.radians(90.0)))
    assert turned.get("blockage", 0) > 1000, "turning towards the west gap reveals the blockage"


def test_stereo_shadow_leaves_no_depth_just_left_of_a_near_box(tmp_path):
    world = world_file(tmp_path, """\
        boxes:
          - {name: crate, centre: [3.0, 3.5], size: [0.5, 1.0], height_m: 0.8}
        """)
    intr = D455_640x480.scaled(320, 240)
    T = level_camera(1.0, 3.0, 0.45)
    truth = Renderer(world, intr, seed=0).true_depth_m(T)
    row = int(intr.cy) + 10
    edge = int(np.flatnonzero(truth[row] < 2.0)[0])  # left edge of the crate's front face
    depth = Renderer(world, intr, seed=0).render(T).depth_mm[row]
    expected_px = intr.fx * NoiseModel().stereo_baseline_m * (1 / 1.75 - 1 / 5.0)
    gap = edge - 1 - int(np.flatnonzero(depth[:edge] > 0)[-1])
    assert gap == pytest.approx(expected_px, abs=1.5)
    plain = Renderer(world, intr, seed=0, noise=NoiseModel(stereo_baseline_m=0.0)).render(T)
    assert (plain.depth_mm[row, edge - 4:edge] > 0).all()


def test_back_projected_depth_lands_on_the_worlds_true_occupancy():
    """Renderer, camera frames and T_world_map agree: obstacle points fall in occupied cells."""
    from scipy.ndimage import binary_dilation

    from common.geometry import invert_transform
    from common.gridmap import GridGeometry

    world = load_world("cluttered")
    intr = D455_640x480.scaled(320, 240)
    T_world_camera = camera_pose_at(1.5, 1.2, math.radians(35.0))
    depth = Renderer(world, intr, seed=0).true_depth_m(T_world_camera)
    v, u = np.nonzero(np.isfinite(depth) & (depth < 8.0))
    z = depth[v, u]
    pts_cam = np.stack([(u - intr.cx) / intr.fx * z, (v - intr.cy) / intr.fy * z, z, np.ones_like(z)])
    pts_map = (invert_transform(world.T_world_map()) @ T_world_camera @ pts_cam)[:3]
    band = (pts_map[2] > 0.05) & (pts_map[2] < 1.0)
    geometry = GridGeometry.centred(16.0, 16.0, 0.1)
    occupied = binary_dilation(world.occupancy(geometry), iterations=1)
    rows, cols = geometry.cell_of(pts_map[0, band], pts_map[1, band])
    assert band.sum() > 5000
    assert occupied[rows, cols].mean() > 0.99
    floor = np.abs(pts_map[2]) < 0.01
    assert floor.sum() > 5000, "the floor is at z = 0 in the map frame"


def test_any_camera_pose_gives_a_frame_with_depth_in_the_sensor_range():
    """Inside boxes, behind walls, upside down, spinning: never an error, never out-of-range depth."""
    from common.geometry import R_BODY_OPTICAL, rotation_from_ypr

    rng = np.random.default_rng(0)
    world = load_world("lab")
    renderer = Renderer(world, D455_640x480.scaled(40, 30), seed=0)
    sx, sy = world.size_xy_m
    for k in range(40):
        position = (rng.uniform(-1, sx + 1), rng.uniform(-1, sy + 1), rng.uniform(-0.5, 3.5))
        R = rotation_from_ypr(*rng.uniform(-math.pi, math.pi, 3)) @ R_BODY_OPTICAL
        frame = renderer.render(make_transform(R, position), angular_rate_rps=float(rng.uniform(0, 3)),
                                stamp_ns=k, angular_velocity_camera_rps=rng.normal(size=3))
        valid = frame.depth_mm[frame.depth_mm > 0]
        assert valid.size == 0 or (valid.min() >= 400 and valid.max() <= 10000)
