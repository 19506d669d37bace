"""Rigid-body helpers shared by every package.

Transforms are 4x4 homogeneous numpy arrays named after the frames they map between:
``T_map_camera`` maps camera coordinates into the map frame (x_map = T_map_camera @ x_camera).
Rotations follow the thesis' Euler convention (yaw about z, pitch about y, roll about x, applied
z-y-x), and angles are radians everywhere.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from bus_schemas import sk8o_msgs_pb2

# Camera optical frame (x right, y down, z forward) expressed in a REP-103 body frame
# (x forward, y left, z up): the rotation that takes optical coordinates to body coordinates.
R_BODY_OPTICAL = np.array(
    [
        [0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
    ]
)


def make_transform(R: np.ndarray, t: np.ndarray | tuple[float, float, float]) -> np.ndarray:
    """Build a 4x4 transform from a 3x3 rotation and a translation."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(t, dtype=float)
    return T


def invert_transform(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform without a general matrix inverse: (R^T, -R^T t)."""
    R = T[:3, :3]
    t = T[:3, 3]
    Ti = np.eye(4)
    Ti[:3, :3] = R.T
    Ti[:3, 3] = -R.T @ t
    return Ti


def rot_z(angle_rad: float) -> NDArray[np.float64]:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle_rad: float) -> NDArray[np.float64]:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_x(angle_rad: float) -> NDArray[np.float64]:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_from_ypr(yaw_rad: float, pitch_rad: float, roll_rad: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll): the inverse of :func:`ypr_from_rotation`."""
    return rot_z(yaw_rad) @ rot_y(pitch_rad) @ rot_x(roll_rad)


def ypr_from_rotation(R: np.ndarray) -> tuple[float, float, float]:
    """Yaw, pitch, roll from a rotation matrix (thesis section 5.1).

    yaw = atan2(r21, r11), pitch = atan2(-r31, sqrt(r32^2 + r33^2)), roll = atan2(r32, r33).
    """
    yaw = math.atan2(R[1, 0], R[0, 0])
    pitch = math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2]))
    roll = math.atan2(R[2, 1], R[2, 2])
    return yaw, pitch, roll


def wrap_angle(angle_rad: float | np.ndarray) -> float | np.ndarray:
    """Wrap to [-pi, pi)."""
    if isinstance(angle_rad, np.ndarray):
        return (angle_rad + np.pi) % (2.0 * np.pi) - np.pi
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def quaternion_from_rotation(R: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of a rotation matrix, w >= 0."""
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        w = 0.25 * s
        x = (m[2, 1] - m[1, 2]) / s
        y = (m[0, 2] - m[2, 0]) / s
        z = (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2.0
        w = (m[2, 1] - m[1, 2]) / s
        x = 0.25 * s
        y = (m[0, 1] + m[1, 0]) / s
        z = (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2.0
        w = (m[0, 2] - m[2, 0]) / s
        x = (m[0, 1] + m[1, 0]) / s
        y = 0.25 * s
        z = (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2.0
        w = (m[1, 0] - m[0, 1]) / s
        x = (m[0, 2] + m[2, 0]) / s
        y = (m[1, 2] + m[2, 1]) / s
        z = 0.25 * s
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return x / n, y / n, z / n, w / n


def rotation_from_quaternion(x: float, y: float, z: float, w: float) -> np.ndarray:
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if n == 0.0:
        raise ValueError("zero-length quaternion")
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rodrigues_align(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation that takes unit vector ``a`` onto unit vector ``b`` (thesis floor alignment).

    n = a x b, s = |n|, c = a.b, R = I + [n]x + [n]x^2 (1 - c) / s^2.
    """
    a = np.asarray(a, dtype=float) / np.linalg.norm(a)
    b = np.asarray(b, dtype=float) / np.linalg.norm(b)
    n = np.cross(a, b)
    s = float(np.linalg.norm(n))
    c = float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        # 180 degrees: rotate about any axis perpendicular to a.
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        K = skew(axis)
        return np.eye(3) + 2.0 * K @ K
    K = skew(n)
    return np.eye(3) + K + K @ K * ((1.0 - c) / (s * s))


def skew(v: np.ndarray) -> NDArray[np.float64]:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def pose2d_from_camera(T_map_camera: np.ndarray) -> tuple[float, float, float]:
    """Planar robot pose (x, y, yaw) in the map frame from a camera pose.

    The camera's optical axis (z) projected on the floor gives the heading, so a camera that
    pitches forward while the robot accelerates does not change the robot's yaw.
    """
    forward = T_map_camera[:3, :3] @ np.array([0.0, 0.0, 1.0])
    yaw = math.atan2(forward[1], forward[0])
    return float(T_map_camera[0, 3]), float(T_map_camera[1, 3]), yaw


def fill_transform(msg: sk8o_msgs_pb2.Transform, T: np.ndarray) -> None:
    """Write a 4x4 transform into a bus `Transform` message (translation + unit quaternion)."""
    msg.translation.x, msg.translation.y, msg.translation.z = (float(v) for v in T[:3, 3])
    msg.rotation.x, msg.rotation.y, msg.rotation.z, msg.rotation.w = quaternion_from_rotation(T[:3, :3])


def transform_from_msg(msg: sk8o_msgs_pb2.Transform) -> np.ndarray:
    """4x4 transform of a bus `Transform` message; ValueError when it carries no rotation."""
    r = msg.rotation
    if r.x == r.y == r.z == r.w == 0.0:
        raise ValueError("transform message has no rotation")
    t = msg.translation
    return make_transform(rotation_from_quaternion(r.x, r.y, r.z, r.w), (t.x, t.y, t.z))
