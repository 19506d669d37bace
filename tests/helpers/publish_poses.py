"""Child process for bus tests: connect to ENDPOINT, wait for a subscriber, publish N slam/pose."""

import sys

from bus import Bus, BusConfig, Node
from bus.wait import wait_for_match
from bus_schemas import sk8o_msgs_pb2 as m

endpoint, count = sys.argv[1], int(sys.argv[2])
node = Node("pose-publisher", Bus(BusConfig.isolated(connect=endpoint)))
pub = node.publisher("executive/status")
if not wait_for_match(pub, 20.0):
    sys.exit("no subscriber matched")
for i in range(count):
    pub.publish(m.MissionStatus(mission="from-child", tick=i, state=m.MissionStatus.RUNNING))
node.close()
