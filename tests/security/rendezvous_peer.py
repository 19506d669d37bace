"""A second sk8o process on the default peer config (but a private rendezvous port): it answers each
executive/command with an executive/status carrying its request id. Prints 'ready', runs until stdin closes.

usage: rendezvous_peer.py RENDEZVOUS_ENDPOINT
"""

import sys

from bus import Bus, BusConfig, Node
from bus_schemas import sk8o_msgs_pb2 as m

node = Node("peer-helper", Bus(BusConfig(rendezvous=sys.argv[1])), owns_bus=True)
node.subscribe("executive/command", lambda r: node.publish(
    "executive/status", m.MissionStatus(mission="helper", command_id=r.msg.request_id, command_accepted=True)))
print("ready", flush=True)
sys.stdin.read()
node.close()
