"""Child process standing in for SLAM on another machine: liveliness "slam", slam/pose at 15 Hz until killed.

Usage: slam_stub.py ENDPOINT CLOCK_AHEAD_S — its clock (and so every stamp) runs CLOCK_AHEAD_S ahead.
"""

import sys

from bus import Bus, BusConfig, Node
from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import WallClock, nanoseconds


class AheadClock(WallClock):
    def __init__(self, ahead_s: float) -> None:
        self.ahead_ns = nanoseconds(ahead_s)

    def now_ns(self) -> int:
        return super().now_ns() + self.ahead_ns


endpoint, ahead_s = sys.argv[1], float(sys.argv[2])
node = Node("slam", Bus(BusConfig.isolated(connect=endpoint)), AheadClock(ahead_s))


def tick() -> None:
    pose = m.SlamPose(source="slam-stub", frame_id="map")
    pose.timestamp.FromNanoseconds(node.clock.now_ns())
    node.publish("slam/pose", pose)


node.every(1.0 / 15.0, tick, name="pose")
print("ready", flush=True)
node.spin()
