"""Zenoh transport of sk8o: configuration, typed publish/subscribe, nodes, recorder, replay.

Clocks and Received live in `common` (Zenoh-free); they are re-exported here for the nodes' convenience.
"""

from bus.config import BusConfig, free_tcp_endpoint
from bus.node import Bus, LatestReader, Node, Publisher
from common.clock import Clock, ReplayClock, SimClock, WallClock
from common.received import Received

__all__ = ["Bus", "BusConfig", "Clock", "LatestReader", "Node", "Publisher", "Received", "ReplayClock",
           "SimClock", "WallClock", "free_tcp_endpoint"]
