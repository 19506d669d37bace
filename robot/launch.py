"""Start the robot-side nodes from a robot config: RealSense source, arbiter, LCM bridge.

This is the hardware half of `sk8o run MISSION --config robot.yaml`. It never falls back to the
simulator: a missing camera or an unreachable LCM network stops it with the reason, and whatever had
already started is closed again (the bridge last, so the motors hear a final zero).
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path

from bus.node import Bus, BusOpenError, Node, install_signal_handlers
from common.clock import Clock
from common.recording import McapRecordingWriter
from robot.arbiter import ArbiterNode
from robot.bridge import BridgeError, LcmBridge
from robot.config import RobotConfig, RobotConfigError, load_robot_config
from robot.realsense import RealSenseError, RealSenseNode

log = logging.getLogger("sk8o.robot")


class RobotLaunchError(RuntimeError):
    """The robot-side stack cannot start on this machine (camera, LCM, bus)."""


@dataclass
class RobotStack:
    """The running robot-side nodes; :meth:`close` stops them in a safe order."""

    bus: Bus
    nodes: list[Node] = field(default_factory=list)
    recorder: McapRecordingWriter | None = None

    def node(self, name: str) -> Node:
        return next(n for n in self.nodes if n.name == name)

    def close(self) -> None:
        # Camera first (no new frames), then arbiter, the bridge last: its close sends zero.
        for n in sorted(self.nodes, key=lambda n: isinstance(n, LcmBridge)):
            n.close()
        self.nodes.clear()
        if self.recorder is not None:
            self.recorder.finish()
        self.bus.close()


def start_robot(config: RobotConfig, clock: Clock | None = None, bus: Bus | None = None,
                lcm_writer: McapRecordingWriter | None = None) -> RobotStack:
    """Start the nodes; raises :class:`RobotLaunchError` (having closed what started) on failure.

    ``lcm_writer``: record the raw LCM link into this (caller-owned) MCAP writer, e.g. the bus
    recorder's, so one recording holds both sides of the edge; otherwise ``lcm.record`` of the config.
    """
    try:
        stack = RobotStack(bus or Bus(config.bus))
    except BusOpenError as exc:
        raise RobotLaunchError(f"{config.source}: cannot start the robot side: {exc}") from exc
    try:
        if lcm_writer is None and config.lcm_record is not None:
            stack.recorder = McapRecordingWriter(config.lcm_record, metadata={"robot": config.robot})
        # The camera first: without it nothing else is started (and nothing has to be undone).
        if config.camera is not None:
            stack.nodes.append(RealSenseNode(stack.bus, clock, settings=config.camera))
        stack.nodes.append(LcmBridge(stack.bus, clock, lcm_url=config.lcm_url, scale=config.scale,
                                     joystick=config.joystick, channels=config.channels,
                                     silence_s=config.silence_s, rate_hz=config.bridge_rate_hz,
                                     watch=config.watch, pose_timeout_s=config.bridge_pose_timeout_s,
                                     record=lcm_writer or stack.recorder))
        stack.nodes.append(ArbiterNode(stack.bus, clock, limits=config.limits, watchdog_s=config.watchdog_s,
                                       manual_hold_s=config.manual_hold_s, pose_timeout_s=config.pose_timeout_s,
                                       rate_hz=config.arbiter_rate_hz))
    except (RealSenseError, BridgeError) as exc:
        stack.close()
        raise RobotLaunchError(f"{config.source}: cannot start the robot side: {exc}") from exc
    except BaseException:
        stack.close()
        raise
    log.info("robot side up: %s", ", ".join(n.name for n in stack.nodes))
    return stack


def run_robot(config: RobotConfig, stop: threading.Event | None = None) -> int:
    """Run the robot side until SIGINT/SIGTERM (or ``stop``); 0 on a clean stop, 2 when it cannot start."""
    stop = stop or threading.Event()
    try:
        stack = start_robot(config)
    except RobotLaunchError as exc:
        print(f"sk8o robot: {exc}", file=sys.stderr)
        return 2
    install_signal_handlers(stop)
    print(f"robot side running: {', '.join(n.name for n in stack.nodes)} (Ctrl-C stops)", flush=True)
    try:
        while not stop.wait(0.2):
            pass
    finally:
        stack.close()
    return 0


def main(argv: list[str] | None = None) -> int:
    """`python3 -m robot.launch --config robot.yaml`: the robot side on its own."""
    parser = argparse.ArgumentParser(description="Start the robot-side nodes (RealSense, arbiter, LCM bridge).")
    parser.add_argument("--config", type=Path, required=True, help="robot config YAML")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        config = load_robot_config(args.config)
    except RobotConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    return run_robot(config)


if __name__ == "__main__":
    sys.exit(main())
