"""Zenoh runtime of sk8o: configuration, clocks, typed publish/subscribe, nodes, recording, replay."""

from bus.clock import Clock, ReplayClock, SimClock, WallClock
from bus.config import BusConfig, free_tcp_endpoint
from bus.node import Bus, LatestReader, Node, Publisher, Received

__all__ = ["Bus", "BusConfig", "Clock", "LatestReader", "Node", "Publisher", "Received", "ReplayClock",
           "SimClock", "WallClock", "free_tcp_endpoint"]
