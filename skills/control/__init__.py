"""Path following: the thesis' carrot law and regulated pure pursuit. No bus code."""

from skills.control.follower import LAWS, CarrotFollower, Command, FollowerError, FollowerParams
from skills.control.path import PathError, Polyline, Projection

__all__ = ["LAWS", "CarrotFollower", "Command", "FollowerError", "FollowerParams", "PathError",
           "Polyline", "Projection"]
