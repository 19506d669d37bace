"""`sk8o node NAME`: run one sk8o node in this process (the same code the simulation runs in-process)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from common.run_metadata import DEFAULT_TICK_RATE_HZ
from sk8o.busargs import (
    add_bus_arguments,
    bus_config_from_args,
    input_error,
    lcm_url,
    positive_int,
    positive_number,
    positive_seconds,
)

NODES = {
    "executive": "tick a mission tree at 15 Hz (inputs: pose, tracking, grid; output: cmd/auto)",
    "perception": "floor plane + occupancy grid from camera/rgbd and a pose topic",
    "slam": "SLAM on camera/rgbd: slam/pose and slam/tracking",
    "arbiter": "manual vs auto, limits, watchdog, e-stop -> cmd/motors",
    "sim": "the simulator: cmd/motors in, camera/rgbd + sim/truth out",
    "bridge": "LCM motor bridge: cmd/motors -> robot references, joystick -> cmd/manual (= sk8o bridge)",
    "camera": "the RealSense D455 of a robot config: camera/rgbd at 15 Hz (never a simulation)",
}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("node", help="run one node (executive, perception, slam, arbiter, sim, ...)",
                       description="Run one sk8o node until Ctrl-C. Across machines give the same "
                       "--connect ENDPOINT (a router, see 'sk8o router') to every node.")
    kinds = p.add_subparsers(dest="node", metavar="NODE")
    for name, what in NODES.items():
        k = kinds.add_parser(name, help=what, description=what)
        add_bus_arguments(k)
        k.add_argument("--clock-offset", type=float, default=0.0, metavar="S",
                       help="run this node's clock S seconds off the machine's (fault-injection and "
                       "multi-machine tests)")
        k.set_defaults(func=globals()[f"_run_{name}"])
        if name == "executive":
            k.add_argument("mission", help="mission YAML file")
            k.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                           help="override a mission parameter, e.g. --set goal.x=4.0")
            k.add_argument("--rate", type=positive_number, default=DEFAULT_TICK_RATE_HZ,
                           help=f"tick rate in Hz (default {DEFAULT_TICK_RATE_HZ:g})")
        elif name == "perception":
            k.add_argument("--pose-topic", choices=["slam/pose", "sim/truth"], default="slam/pose",
                           help="where map-frame poses come from (default slam/pose)")
            k.add_argument("--integrate-every", type=positive_int, default=1, metavar="N",
                           help="integrate every N-th frame (default 1)")
            k.add_argument("--grid-period", type=positive_seconds, default=1.5, metavar="S",
                           help="publish map/grid every S seconds (default 1.5)")
        elif name in ("camera", "arbiter"):
            k.add_argument("--config", type=Path, default=None, metavar="ROBOT_YAML",
                           help="robot config YAML: its camera section (camera) or its limits and arbiter "
                           "section (arbiter), and its bus section unless bus options are given here")
        elif name == "slam":
            k.add_argument("--backend", default="orb", help="tracker backend: orb (default) or orbslam3")
        elif name == "bridge":
            k.add_argument("--config", type=Path, default=None, help="robot config YAML (lcm, scale sections)")
            k.add_argument("--lcm-url", type=lcm_url, default=None, help="LCM URL (default udpm://239.255.76.67:7667?ttl=0)")
            k.add_argument("--record", type=Path, default=None, metavar="MCAP", help="record the raw LCM link")
        elif name == "sim":
            k.add_argument("--world", default="lab", help="world name or YAML file (default lab)")
            k.add_argument("--lockstep", action="store_true",
                           help="step as fast as the consumers allow instead of in real time")
            k.add_argument("--seed", type=int, default=0)
            k.add_argument("--width", type=int, default=640)
            k.add_argument("--height", type=int, default=480)
            k.add_argument("--motor-link", choices=["bus", "lcm"], default="bus",
                           help="where the motor references come from: cmd/motors on the bus (default), or "
                           "the LCM motion_ref_t the bridge sends, as SK8O's motor controller receives them "
                           "(then robot_state_t goes back over LCM)")
            k.add_argument("--lcm-url", type=lcm_url, default=None, metavar="URL",
                           help="LCM URL for --motor-link lcm (default udpm://239.255.76.67:7667?ttl=0)")
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _clock(args: argparse.Namespace):
    """The node's clock: None (the machine's wall clock) unless --clock-offset asks for another."""
    import math

    offset = getattr(args, "clock_offset", 0.0)
    if not math.isfinite(offset):
        input_error(f"sk8o node {args.node}: --clock-offset must be a finite number of seconds")
    if offset == 0.0:
        return None
    from common.clock import OffsetWallClock

    return OffsetWallClock(offset)


def _run_executive(args: argparse.Namespace) -> int:
    from bus import Bus
    from executive.mission import MissionErrors, load_mission
    from executive.node import ExecutiveNode

    try:
        mission = load_mission(args.mission, overrides=args.set)
    except MissionErrors as exc:
        for e in exc.errors:
            print(e, file=sys.stderr)
        return 2
    node = ExecutiveNode(mission, Bus(bus_config_from_args(args)), _clock(args), rate_hz=args.rate, owns_bus=True)
    node.start()
    node.spin()
    return 0


def _run_perception(args: argparse.Namespace) -> int:
    from perception.node import PerceptionConfig, run_perception_node

    run_perception_node(bus_config_from_args(args), PerceptionConfig(
        pose_topic=args.pose_topic, integrate_every=args.integrate_every, publish_period_s=args.grid_period),
        clock=_clock(args))
    return 0


def _run_slam(args: argparse.Namespace) -> int:
    from perception.slam_node import run_slam_node

    return run_slam_node(bus_config_from_args(args), backend=args.backend, clock=_clock(args))


def _robot_config(args: argparse.Namespace):
    """The robot config named by --config (None without one); exits 2 with its positioned error."""
    from robot.config import RobotConfigError, load_robot_config

    if getattr(args, "config", None) is None:
        return None
    try:
        return load_robot_config(args.config)
    except (RobotConfigError, OSError) as exc:
        input_error(f"sk8o node {args.node}: {exc}")


def _node_bus(args: argparse.Namespace, config):
    """The bus options given here, else the robot config's bus section, else the default."""
    from bus import Bus
    from sk8o.commands.bridge import _bus_options_given

    if config is not None and not _bus_options_given(args):
        return Bus(config.bus)
    return Bus(bus_config_from_args(args))


def _run_arbiter(args: argparse.Namespace) -> int:
    from robot.arbiter import run

    config = _robot_config(args)
    settings = {} if config is None else dict(
        limits=config.limits, watchdog_s=config.watchdog_s, manual_hold_s=config.manual_hold_s,
        pose_timeout_s=config.pose_timeout_s, rate_hz=config.arbiter_rate_hz)
    run(_node_bus(args, config), _clock(args), **settings)
    return 0


def _run_camera(args: argparse.Namespace) -> int:
    from bus.node import BusOpenError
    from robot.realsense import RealSenseError, RealSenseNode

    config = _robot_config(args)
    if config is None:
        print("sk8o node camera: needs --config ROBOT_YAML (its camera section says which D455 and how)",
              file=sys.stderr)
        return 2
    if config.camera is None:
        print(f"sk8o node camera: {args.config}: no camera section; the D455 needs one", file=sys.stderr)
        return 2
    try:
        bus = _node_bus(args, config)
    except BusOpenError as exc:
        print(f"sk8o node camera: {exc}", file=sys.stderr)
        return 2
    try:
        node = RealSenseNode(bus, _clock(args), settings=config.camera)
    except RealSenseError as exc:
        bus.close()
        print(f"sk8o node camera: {exc}", file=sys.stderr)
        return 2
    try:
        node.spin()
    finally:
        bus.close()
    return 0


def _run_bridge(args: argparse.Namespace) -> int:
    from sk8o.commands.bridge import run

    if _clock(args) is not None:
        print("sk8o node bridge: --clock-offset is not supported by the bridge (it runs on the machine's "
              "clock)", file=sys.stderr)
        return 2
    return run(args)


def _run_sim(args: argparse.Namespace) -> int:
    from bus import Bus
    from sim.node import serve

    clock = _clock(args)
    if clock is not None and args.lockstep:
        print("sk8o node sim: --clock-offset needs real time (a lockstep sim runs its own simulated clock)",
              file=sys.stderr)
        return 2
    from sim.world import WorldError, load_world

    try:
        world = load_world(args.world)  # before the bus or LCM opens: a wrong world is an input error
    except WorldError as exc:
        print(f"sk8o node sim: {exc}", file=sys.stderr)
        return 2
    board = None
    if args.motor_link == "lcm" and args.lockstep:
        print("sk8o node sim: --motor-link lcm needs real time (a lockstep sim waits for cmd/motors on the bus)",
              file=sys.stderr)
        return 2
    if args.motor_link == "lcm":
        from bus_schemas.lcm_link import DEFAULT_LCM_URL
        from sim.motor_board import LcmMotorBoard, MotorBoardError

        try:
            board = LcmMotorBoard(args.lcm_url or DEFAULT_LCM_URL)
        except MotorBoardError as exc:
            print(f"sk8o node sim: {exc}", file=sys.stderr)
            return 2
    return serve(world, Bus(bus_config_from_args(args)), mode="lockstep" if args.lockstep else "realtime",
                 seed=args.seed, width=args.width, height=args.height, clock=clock, motor_board=board)
