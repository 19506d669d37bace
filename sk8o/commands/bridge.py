"""`sk8o bridge`: the LCM motor bridge between the bus and SK8O's motor controller."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sk8o.busargs import add_bus_arguments, bus_config_from_args, lcm_url


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bridge", help="LCM motor bridge: cmd/motors -> motion references, joystick -> cmd/manual",
        description="Send cmd/motors to the motor controller as LCM motion references (robot units, "
        "15 Hz), bring the joystick's LCM messages onto cmd/manual and the controller's state onto "
        "robot/state. Sends zero by itself when cmd/motors is silent for 0.3 s or the arbiter or "
        "executive goes away. Settings come from the robot config; options here override it.")
    p.add_argument("--config", type=Path, default=None, help="robot config YAML (lcm, scale, bridge sections)")
    p.add_argument("--lcm-url", type=lcm_url, default=None, help="LCM URL (default udpm://239.255.76.67:7667?ttl=0)")
    p.add_argument("--record", type=Path, default=None, metavar="MCAP",
                   help="record the raw LCM bytes crossing the link into this MCAP file")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from bus.node import Bus
    from common.recording import McapRecordingWriter
    from robot.bridge import BridgeError, LcmBridge, ScaleConfigError
    from robot.config import RobotConfig, RobotConfigError, load_robot_config

    try:
        config = load_robot_config(args.config) if args.config else RobotConfig()
    except RobotConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    record_path = args.record or config.lcm_record
    writer = McapRecordingWriter(record_path) if record_path else None
    bus = Bus(bus_config_from_args(args)) if not args.config or _bus_options_given(args) else Bus(config.bus)
    try:
        bridge = LcmBridge(bus, lcm_url=args.lcm_url or config.lcm_url, scale=config.scale,
                           joystick=config.joystick, channels=config.channels, silence_s=config.silence_s,
                           rate_hz=config.bridge_rate_hz, watch=config.watch,
                           pose_timeout_s=config.bridge_pose_timeout_s, record=writer)
    except (BridgeError, ScaleConfigError) as exc:
        print(f"sk8o bridge: {exc}", file=sys.stderr)
        bus.close()
        return 2
    try:
        bridge.spin()
    finally:
        bus.close()
        if writer is not None:
            writer.finish()
    return 0


def _bus_options_given(args: argparse.Namespace) -> bool:
    return any(getattr(args, k, None) for k in ("robot", "mode", "connect", "listen", "bus_config", "no_scouting",
                                                "tls_root_ca", "tls_cert", "tls_key", "no_mtls", "access_control",
                                                "zenoh_config"))
