"""The one place that builds ``slam/pose`` (sk8o.SlamPose) and ``slam/tracking`` (sk8o.TrackingStatus).

The SLAM node (``perception/slam_node.py``) and the lockstep pipeline (``perception/pipeline.py``)
both publish these; they build them here, so the two can never drift apart. No bus in sight.
"""

from __future__ import annotations

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from common.geometry import R_BODY_OPTICAL, fill_transform, pose2d_from_camera, ypr_from_rotation
from perception.slam.core import SlamOutput
from perception.slam.rates import AngularRates
from perception.slam.types import TrackingState

# The tracker's state -> the wire enum of sk8o.TrackingStatus.
TRACKING_STATE = {
    TrackingState.INITIALISING: m.TrackingStatus.INITIALISING,
    TrackingState.OK: m.TrackingStatus.OK,
    TrackingState.LOST: m.TrackingStatus.LOST,
    TrackingState.RELOCALISED: m.TrackingStatus.RELOCALISED,
}


def pose_message(T_map_camera: np.ndarray, stamp_ns: int, rates: AngularRates, source: str,
                 map_id: str = "") -> m.SlamPose:
    """``slam/pose`` of a map-frame camera pose: the transform, the 2-D robot pose, attitude and rates.

    ``map_id`` names the map frame (new each time a SLAM aligns its map to the floor), so consumers
    can tell a restarted SLAM's frame from the one their grid and goal are in.
    """
    msg = m.SlamPose(frame_id="map", source=source, map_id=map_id)
    msg.timestamp.FromNanoseconds(int(stamp_ns))
    fill_transform(msg.t_map_camera, T_map_camera)
    x, y, yaw = pose2d_from_camera(T_map_camera)
    msg.robot.x_m, msg.robot.y_m, msg.robot.yaw_rad = x, y, yaw
    _, pitch, roll = ypr_from_rotation(T_map_camera[:3, :3] @ R_BODY_OPTICAL.T)
    msg.yaw_rad, msg.pitch_rad, msg.roll_rad = yaw, pitch, roll
    msg.yaw_rate_rps, msg.pitch_rate_rps, msg.roll_rate_rps = (
        rates.yaw_rate_rps, rates.pitch_rate_rps, rates.roll_rate_rps)
    return msg


def new_map_id() -> str:
    """A fresh map-frame name: unique per SLAM start (and alignment)."""
    import uuid

    return uuid.uuid4().hex[:12]


def tracking_message(state: m.TrackingStatus.State, stamp_ns: int, backend: str, inliers: int = 0, matches: int = 0,
                     reason: str = "") -> m.TrackingStatus:
    """``slam/tracking`` with a wire state (``m.TrackingStatus.OK``, ...)."""
    msg = m.TrackingStatus(state=state, inliers=int(inliers), matches=int(matches), reason=reason, backend=backend)
    msg.timestamp.FromNanoseconds(int(stamp_ns))
    return msg


def slam_tracking_message(out: SlamOutput, backend: str) -> m.TrackingStatus:
    """``slam/tracking`` of one ``SlamCore.process`` result, stamped with its frame."""
    return tracking_message(TRACKING_STATE[out.state], out.stamp_ns, backend, out.quality.inliers,
                            out.quality.matches, out.reason)


__all__ = ["TRACKING_STATE", "pose_message", "slam_tracking_message", "tracking_message"]
