"""RGB-D SLAM: one tracker interface, the OpenCV ORB backend, an optional ORB-SLAM3 adapter,
loop closing with a pose graph, and trajectory evaluation."""

from perception.slam.core import SlamCore, SlamOutput
from perception.slam.factory import make_tracker
from perception.slam.rates import AngularRates, RateEstimator
from perception.slam.types import (
                                   SlamBackendUnavailable,
                                   SlamInputError,
                                   Tracker,
                                   TrackingState,
                                   TrackQuality,
                                   TrackResult,
)

__all__ = ["SlamCore", "SlamOutput", "make_tracker", "AngularRates", "RateEstimator",
           "SlamBackendUnavailable", "SlamInputError", "Tracker", "TrackingState", "TrackQuality",
           "TrackResult"]
