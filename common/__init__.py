"""Zenoh-free data code shared by every package: geometry, the occupancy grid map, the camera model,
MCAP recordings, clocks and the received-message type. Nothing here imports the transport (`bus/`),
so the planner, the follower and the mapper load without Zenoh (tests/test_layering.py).
"""
