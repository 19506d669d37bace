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
    p.add_argument("--processes", action="store_true",
                   help="every node in its own process (camera, bridge, arbiter, SLAM, perception, executive, "
                   "recorder), launched and stopped in order by robot/topology.py - the topology "
                   "'sk8o sim --processes' runs in simulation; logs go next to the recording or to runs/")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bus import Node
    from bus.node import install_signal_handlers
    from bus.recorder import Recorder
    from common.run_metadata import DEFAULT_TICK_RATE_HZ, rerun_metadata
    from executive.mission import MissionErrors, load_mission
    from executive.node import ExecutiveNode
    from perception.node import PerceptionConfig, PerceptionNode
    from perception.slam_node import SlamNode
    from robot.config import RobotConfigError, load_robot_config
    from robot.launch import RobotLaunchError, start_robot
    from skills.planning.kernels import implementation as planner_searches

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
    if args.processes:
        return _run_processes(args, mission, config)
    from bus import Bus

    bus = Bus(config.bus)
    recorder = None
    if args.record:  # one file for the bus and the raw LCM link
        recorder_node = Node("recorder", bus)
        recorder = Recorder(recorder_node, args.record, metadata=rerun_metadata(
            args.mission, args.set, 1.0 / DEFAULT_TICK_RATE_HZ, planner_searches()))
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


def _run_processes(args: argparse.Namespace, mission, config) -> int:
    """The robot's process topology (robot/topology.py): start in order, wait for the mission, stop in order."""
    import threading
    import time

    from bus import Bus, Node
    from bus.node import BusOpenError, install_signal_handlers
    from bus.wait import Liveliness
    from bus_schemas import sk8o_msgs_pb2 as m
    from robot.distributed import RECORDED_TOPICS, TERMINAL
    from robot.topology import ROBOT_ROLES, Launcher, LaunchError, RobotProcesses

    fixed = [ep for ep in config.bus.listen if not ep.endswith(":0")]
    if fixed:
        print(f"sk8o run: {args.config}: bus.listen {fixed[0]} is a fixed endpoint, which only one process can "
              "open; with --processes use mode: client and a router (deploy/robot.yaml), or a peer without listen "
              "(the loopback rendezvous)", file=sys.stderr)
        return 2
    try:
        bus = Bus(config.bus)
    except BusOpenError as exc:
        print(f"sk8o run: {exc}", file=sys.stderr)
        return 2
    logdir = (args.record.with_suffix(".logs") if args.record
              else Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-{mission.name}.logs")
    topology = RobotProcesses(mission=args.mission.resolve(), config=args.config.resolve(), overrides=tuple(args.set),
                              record=args.record.resolve() if args.record else None, record_topics=RECORDED_TOPICS)
    live = Liveliness(bus)
    launcher = Launcher(topology.roles(), logdir, live)
    watcher = Node("operator", bus)
    done = threading.Event()
    final: list = []

    def on_status(r) -> None:
        if r.sender == "executive" and r.msg.state in TERMINAL and not final:
            final.append(r.msg)
            done.set()

    watcher.subscribe("executive/status", on_status)
    install_signal_handlers(done)
    try:
        try:
            launcher.start_all(ROBOT_ROLES)
        except LaunchError as exc:
            print(f"sk8o run: {exc}", file=sys.stderr)
            return 2
        print(f"running {mission.name} on {config.robot}: {len(launcher.procs)} processes, logs in {logdir} "
              "(Ctrl-C stops, motors get zero)", flush=True)
        while not done.wait(0.5):
            gone = [p for p in launcher.procs.values() if not p.alive()]
            if gone:
                for p in gone:
                    last = [line for line in p.errors().splitlines() if line.strip()]
                    print(f"sk8o run: {p.label} exited with status {p.popen.returncode}: "
                          f"{last[-1] if last else '(no output)'}", file=sys.stderr)
                print(f"sk8o run: stopping every process (logs in {logdir})", file=sys.stderr)
                # A node that could not start (exit 2: no camera, no LCM, bad config) is a start failure.
                return 2 if any(p.popen.returncode == 2 for p in gone) else 1
        if not final:
            print(f"{mission.name}: stopped by the operator")
            return 1
        status = final[0]
        print(f"{mission.name}: {m.MissionStatus.State.Name(status.state).lower()} {status.reason}")
        return 0 if status.state == m.MissionStatus.SUCCEEDED else 1
    finally:
        launcher.stop_all()  # the executive first, the bridge last but one: the motors hear a final zero
        watcher.close()
        live.close()
        bus.close()
        launcher.kill_all()

