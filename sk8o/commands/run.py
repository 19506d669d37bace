"""`sk8o run MISSION --config robot.yaml`: the mission on the real robot, never in simulation.

Starts the robot side from the config (RealSense D455, arbiter, LCM bridge), the perception side
(SLAM, floor, mapping) and the executive in this process on the configured bus, and runs until the
mission ends or Ctrl-C. A missing camera, LCM network or config is an error with the reason; nothing
falls back to the simulator.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run a mission on the robot (camera, LCM bridge, arbiter, executive)",
                       description=__doc__.split("\n\n", 1)[1] if __doc__ else None)
    p.add_argument("mission", type=Path, help="mission YAML file")
    p.add_argument("--config", type=Path, required=True, help="robot config YAML (see deploy/robot.yaml)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a mission parameter")
    p.add_argument("--record", type=Path, default=None, metavar="FILE",
                   help="record the bus to this MCAP file while the mission runs")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bus import Node
    from bus.node import install_signal_handlers
    from bus.recorder import Recorder
    from executive.mission import MissionErrors, load_mission
    from executive.node import ExecutiveNode
    from perception.node import PerceptionConfig, PerceptionNode
    from perception.slam_node import SlamNode
    from robot.config import RobotConfigError, load_robot_config
    from robot.launch import RobotLaunchError, start_robot

    try:
        mission = load_mission(args.mission, overrides=args.set)
    except MissionErrors as exc:
        for e in exc.errors:
            print(e, file=sys.stderr)
        return 2
    try:
        config = load_robot_config(args.config)
    except (RobotConfigError, OSError) as exc:
        print(f"sk8o run: {exc}", file=sys.stderr)
        return 2
    if config.camera is None:
        print(f"sk8o run: {args.config}: no camera configured; a mission needs the D455", file=sys.stderr)
        return 2
    from bus import Bus

    bus = Bus(config.bus)
    recorder = None
    if args.record:  # one file for the bus and the raw LCM link
        recorder_node = Node("recorder", bus)
        recorder = Recorder(recorder_node, args.record, metadata={"mission": str(args.mission.resolve())})
    try:
        stack = start_robot(config, bus=bus, lcm_writer=recorder.writer if recorder else None)
    except RobotLaunchError as exc:
        if recorder is not None:
            recorder.close()
        bus.close()
        print(f"sk8o run: {exc}", file=sys.stderr)
        return 2
    extra = []
    try:
        slam = SlamNode(bus)
        perception = Node("perception", bus)
        PerceptionNode(perception, PerceptionConfig(pose_topic="slam/pose"))
        executive = ExecutiveNode(mission, bus)
        extra = [executive, perception, slam]
        executive.start()
        install_signal_handlers(executive.stop_event)
        print(f"running {mission.name} on {config.robot} (Ctrl-C stops, motors get zero)", flush=True)
        while not executive.stop_event.wait(0.5):
            if executive.executive.finished:
                break
        ex = executive.executive
        print(f"{mission.name}: {ex.state} {ex.reason}")
        return 0 if ex.state == 3 else 1
    finally:
        for n in extra:
            n.close()
        stack.close()  # the bridge last: the motors hear a final zero
        if recorder is not None:
            recorder.close()
