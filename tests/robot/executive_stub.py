"""Child process standing in for the executive: liveliness token "executive", cmd/auto at 15 Hz until killed.

With "slam" it also stands in for a tracking SLAM on the same machine (slam/pose at 15 Hz), which
the arbiter and the bridge need before autonomy may move the robot.

Usage: executive_stub.py ENDPOINT SPEED_MPS YAW_RATE_RPS [peer|client] [slam]
"""

import sys

from bus import Bus, BusConfig, Node
from bus_schemas import sk8o_msgs_pb2 as m

endpoint, speed, yaw_rate = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
mode = sys.argv[4] if len(sys.argv) > 4 else "peer"
node = Node("executive", Bus(BusConfig.isolated(connect=endpoint, mode=mode)))


def tick() -> None:
    msg = m.VelocityCommand(speed_mps=speed, yaw_rate_rps=yaw_rate, source="executive-stub")
    msg.timestamp.FromNanoseconds(node.clock.now_ns())
    node.publish("cmd/auto", msg)


node.every(1.0 / 15.0, tick, name="cmd-auto")
if "slam" in sys.argv[5:]:
    slam = Node("slam", node.bus)
    slam.every(1.0 / 15.0, lambda: slam.publish("slam/pose", m.SlamPose(source="executive-stub")), name="pose")
print("ready", flush=True)
node.spin()
