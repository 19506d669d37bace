"""`sk8o sim MISSION`: the whole stack in simulation, in one process, with a summary at the end."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from sk8o.busargs import add_bus_arguments, bus_config_from_args, non_negative_int, positive_seconds


def _cover(text: str):
    from sim.scenario import CameraCover, CameraCoverNear

    try:
        where, duration = text.split(":")
        if "," in where:
            x, y, r = (float(v) for v in where.split(","))
            if not (r > 0 and float(duration) > 0):
                raise ValueError
            return CameraCoverNear(x, y, r, float(duration))
        start = float(where)
        if not (start >= 0 and float(duration) > 0):
            raise ValueError
        return CameraCover(start, float(duration))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not START:DURATION (seconds, e.g. 20:2) or X,Y,R:DURATION "
                                         "(within R m of the map point X,Y, e.g. 5.2,0,0.3:7)") from None


def _resolution(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not WIDTHxHEIGHT, e.g. 320x240") from None
    if w < 64 or h < 48 or w * 3 != h * 4:
        raise argparse.ArgumentTypeError(f"resolution {w}x{h} must be 4:3 and at least 64x48")
    return w, h


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sim", help="run a mission in simulation with the full stack",
        description="Run MISSION with the simulated D455 -> SLAM -> floor + mapping -> executive -> "
        "arbiter -> SK8O dynamics, all in this process on the embedded Zenoh bus (peer mode, no "
        "router). Prints a live status line and a summary; writes an MCAP recording and a PNG of "
        "the run. Exit status 0 only when the mission succeeded; any contact with an obstacle fails it.")
    p.add_argument("mission", type=Path, help="mission YAML file, e.g. missions/reach_goal.yaml")
    p.add_argument("--world", default=None, help="world name or file (default: the mission's, else lab)")
    p.add_argument("--seed", type=int, default=0, help="simulator seed (default 0)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--lockstep", action="store_true", default=True,
                      help="as fast as possible, every step in order (default)")
    mode.add_argument("--realtime", action="store_true", help="pace the simulation to the wall clock")
    p.add_argument("--record", type=Path, default=None, metavar="FILE",
                   help="recording to write (default runs/<time>-<mission>[-<world>].mcap, never an existing file)")
    p.add_argument("--no-record", action="store_true", help="do not record")
    p.add_argument("--record-camera-every", type=non_negative_int, default=15, metavar="N",
                   help="record every N-th camera frame (default 15: 1 Hz; 0: none; 1: all, 1.5 MB each)")
    p.add_argument("--raw-only", action="store_true",
                   help="record sk8o's messages only, without the Foxglove channels derived from them "
                   "(transforms, poses, markers, camera images, the tree as text)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a mission parameter, e.g. --set goal.x=4.0 (repeatable)")
    p.add_argument("--pose-source", choices=["slam", "truth"], default="slam",
                   help="slam (default) or the simulator's ground truth, to tell perception faults "
                   "from decision faults")
    p.add_argument("--resolution", type=_resolution, default=(640, 480), metavar="WxH",
                   help="camera resolution (default 640x480, the thesis'); 320x240 runs faster")
    p.add_argument("--cover-camera", type=_cover, action="append", default=[], metavar="START:DURATION",
                   help="cover the lens from START for DURATION seconds of sim time, or X,Y,R:DURATION from when "
                        "the robot first comes within R m of the map point (X, Y) (repeatable)")
    p.add_argument("--max-time", type=positive_seconds, default=300.0, metavar="S",
                   help="sim time limit (default 300 s; with --processes: wall time from launch, start-up included)")
    p.add_argument("--threads", type=int, choices=[1, 2], default=2,
                   help="lockstep: 2 (default) extracts ORB levels, renders depth, maps and writes the recording on a "
                   "second core beside the serial render -> SLAM -> executive chain; 1 keeps everything on one "
                   "thread. The run is the same either way, only its speed changes")
    p.add_argument("--processes", action="store_true",
                   help="the robot's own topology: every node in its own process (camera/simulator, SLAM, "
                   "perception, executive, arbiter, LCM bridge, recorder) meeting at a Zenoh router on a free "
                   "loopback port, in real time; the simulator receives the bridge's motion_ref_t over real LCM "
                   "as SK8O's motor board does. The summary adds frame->motor latency, dropped frames, tick "
                   "overruns, CPU per process and start-up time")
    p.add_argument("--start-order", choices=["dependency", "reverse"], default="dependency",
                   help="with --processes: launch inputs before their consumers (default) or the reverse; "
                   "every node waits for its inputs, so both run the mission")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--quiet", action="store_true", help="no live status line")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def _fresh_recording_path(mission: str, world: str | None) -> Path:
    """runs/<time>-<mission>[-<world>].mcap, claimed atomically: two runs started in the same second
    (a sweep, two terminals) never write into one file."""
    import os

    stem = f"{time.strftime('%Y%m%d-%H%M%S')}-{mission}" + (f"-{Path(world).stem}" if world else "")
    Path("runs").mkdir(exist_ok=True)
    for n in range(1, 1000):
        path = Path("runs") / (f"{stem}.mcap" if n == 1 else f"{stem}-{n}.mcap")
        try:
            os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            return path
        except FileExistsError:
            continue
    raise OSError(f"no free recording name for {stem} in runs/")


def _discard_unused(record: Path | None) -> None:
    """A run that never started leaves no empty recording behind (the name was claimed up front)."""
    if record is not None and record.exists() and record.stat().st_size == 0:
        record.unlink()


def run(args: argparse.Namespace) -> int:
    from executive.mission import MissionErrors
    from sim.scenario import ScenarioConfig, run_scenario
    from sim.world import WorldError
    from sk8o.status import StatusLine

    if not args.mission.exists():
        print(f"sk8o sim: {args.mission}: no such mission file", file=sys.stderr)
        return 2
    from scenarios.loader import is_scenario_file

    if args.mission.is_file() and is_scenario_file(args.mission):
        print(f"sk8o sim: {args.mission} is a scenario file, not a mission: run it with 'sk8o test {args.mission}'",
              file=sys.stderr)
        return 2
    if args.processes:
        return _run_processes(args)
    record = None
    if not args.no_record:
        record = args.record or _fresh_recording_path(args.mission.stem, args.world)
    cfg = ScenarioConfig(mission=str(args.mission), overrides=tuple(args.set), world=args.world,
                         seed=args.seed, width=args.resolution[0], height=args.resolution[1],
                         pose_source=args.pose_source, record=str(record) if record else None,
                         record_camera_every=args.record_camera_every if record else 0,
                         foxglove=not args.raw_only, max_sim_s=args.max_time, realtime=args.realtime,
                         covers=tuple(args.cover_camera), threads=args.threads,
                         bus=bus_config_from_args(args))
    line = StatusLine()
    try:
        summary, _ = run_scenario(cfg, status=None if args.quiet or args.json else line.update)
    except MissionErrors as exc:
        _discard_unused(record)
        for e in exc.errors:
            print(e, file=sys.stderr)
        return 2
    except WorldError as exc:
        _discard_unused(record)
        print(f"sk8o sim: {exc}", file=sys.stderr)
        return 2
    except BaseException:
        _discard_unused(record)
        raise
    line.done()
    if record is not None:
        summary.picture = _picture(record)
        _audit(summary, record)
    if args.json:
        print(json.dumps(summary.to_dict()))
    else:
        print(format_summary(summary))
    return 0 if summary.success else 1


def _run_processes(args: argparse.Namespace) -> int:
    """`sk8o sim --processes`: the mission on the robot's process topology (robot/distributed.py)."""
    from executive.mission import MissionErrors, load_mission
    from executive.mission.worlds import mission_world
    from robot.distributed import DistributedConfig, DistributedRun
    from robot.topology import ROLES
    from sim.world import WorldError, load_world
    from sk8o.status import StatusLine

    unsupported = [flag for flag, used in (("--pose-source truth", args.pose_source != "slam"),
                                           ("--cover-camera", bool(args.cover_camera)),
                                           ("--no-record", args.no_record)) if used]
    if unsupported:
        print(f"sk8o sim: --processes does not support {', '.join(unsupported)} (the summary is read from the "
              "recording; the camera is the simulator process)", file=sys.stderr)
        return 2
    try:  # the same checks as a lockstep run, before any process starts
        mission = load_mission(args.mission, overrides=args.set)
        world = args.world or mission_world(mission) or "lab"
        load_world(world)
    except MissionErrors as exc:
        for e in exc.errors:
            print(e, file=sys.stderr)
        return 2
    except WorldError as exc:
        print(f"sk8o sim: {exc}", file=sys.stderr)
        return 2
    record = args.record or _fresh_recording_path(args.mission.stem, args.world)
    order = ROLES if args.start_order == "dependency" else tuple(reversed(ROLES))
    cfg = DistributedConfig(mission=args.mission, record=Path(record), overrides=tuple(args.set), world=world,
                            seed=args.seed, width=args.resolution[0], height=args.resolution[1],
                            max_time_s=args.max_time, start_order=order)
    line = StatusLine()
    try:
        summary = DistributedRun(cfg, status=None if args.quiet or args.json else line.update).run()
    except RuntimeError as exc:
        line.done()
        _discard_unused(Path(record))
        print(f"sk8o sim: {exc}", file=sys.stderr)
        return 2
    except BaseException:
        _discard_unused(Path(record))
        raise
    line.done()
    if args.json:
        print(json.dumps(summary.to_dict()))
    else:
        print(format_distributed(summary))
    return 0 if summary.success else 1


def _audit(summary, record: Path) -> None:
    """The recording's safety audit, the one `sk8o check` prints, joins the in-run auditor's findings:
    what the file shows is what anyone checking it later will see."""
    from debug.check import check_recording

    audited = check_recording(record)
    summary.safety_violations = list(dict.fromkeys([*summary.safety_violations, *audited.violations]))


def _picture(record: Path) -> str | None:
    """PNG of the run next to the recording (grid, paths, trajectories, goal)."""
    try:
        from debug.plot import plot_recording
    except ImportError:
        return None
    out = record.with_suffix(".png")
    try:
        plot_recording(record, out)
    except Exception as exc:  # noqa: BLE001 - a failed picture must not hide the result
        print(f"sk8o sim: could not draw {out}: {exc}", file=sys.stderr)
        return None
    return str(out)


def _contact_text(s) -> str:
    """`none`, or the first contact: what, when, where (map frame) and how long in contact."""
    if not s.contacts:
        return "none"
    where = f" ({s.contact_xy[0]:.2f}, {s.contact_xy[1]:.2f})" if s.contact_xy else ""
    more = f", {s.contacts} contacts" if s.contacts > 1 else ""
    return (f"FAILED: {s.contact_obstacle or 'an obstacle'} at t={s.first_contact_s:.1f} s{where}, "
            f"{s.contact_time_s:.1f} s in contact{more}")


def _outcome_rows(s, how: str, time_text: str) -> list[tuple[str, str]]:
    """The rows both modes start with: what ran, how it ended, how far it drove."""
    verdict = "SUCCEEDED" if s.success else s.result.upper()
    return [
        ("mission", f"{s.mission} in world {s.world} ({s.resolution}, {how})"),
        ("result", f"{verdict}: {s.reason}"),
        ("time", time_text),
        ("path driven", f"{s.path_length_m:.2f} m, {_goal_text(s.distance_to_goal_m)}"),
        ("replans", str(s.replans)),
    ]


def _safety_rows(s, contact: str) -> list[tuple[str, str]]:
    return [
        ("clearance", f"{s.min_clearance_m:.2f} m minimum to any obstacle"),
        ("contact", contact),
        ("safety", _safety_text(s.safety_violations)),
    ]


def format_summary(s) -> str:
    rows = _outcome_rows(s, f"pose from {s.pose_source}", f"{s.sim_time_s:.1f} s simulated in "
                         f"{s.wall_time_s:.1f} s wall ({s.speed_x_realtime:.1f}x real time)")
    rows.append(("time lost", f"{s.time_tracking_lost_s:.1f} s tracking lost, "
                              f"{s.time_rate_paused_s:.1f} s mapping paused"))
    rows += _safety_rows(s, _contact_text(s))
    if s.recording:
        rows.append(("recording", s.recording))
    if s.picture:
        rows.append(("picture", s.picture))
    return _table(rows)


def format_distributed(s) -> str:
    """The lockstep summary's rows, then this mode's own."""
    contact = "none" if not s.contacts else f"FAILED: {s.contact_obstacle or 'an obstacle'}, {s.contacts} contacts"
    skipped = ", ".join(f"{r} skipped {s.frames_skipped.get(r, 0)}" for r in ("slam", "perception"))
    cpu = ", ".join(f"{p.role} {p.cpu_percent:.0f}%" + (f" ({p.restarts} restarts)" if p.restarts else "")
                    for p in sorted(s.processes, key=lambda p: -p.cpu_percent))
    rows = _outcome_rows(s, "every node its own process, real time", f"{s.time_s:.1f} s wall")
    rows += _safety_rows(s, contact)
    rows += [
        ("frame->motor", _latency_text(s.latency_ms, s.latency_samples)),
        ("frames", f"{s.frames_published} published; {skipped} ({s.dropped_percent:.1f} % dropped)"),
        ("tick overruns", str(s.tick_overruns)),
        ("start-up", _startup_text(s.first_command_s, s.startup_s)),
        ("CPU", cpu),
        ("recording", s.recording),
        ("logs", s.logs),
    ]
    return _table(rows)


def _goal_text(distance_m: float) -> str:
    return f"ends {distance_m:.2f} m from the goal" if math.isfinite(distance_m) else "no goal"


def _latency_text(lat: dict[str, float], samples: int) -> str:
    if not samples:
        return "no camera frame reached the motors"
    return f"p50 {lat['p50']:.1f} ms, p99 {lat['p99']:.1f} ms, max {lat['max']:.1f} ms over {samples} frames"


def _startup_text(first_command_s: float, startup_s: float) -> str:
    """Launch to the first motor command and to the first move; either may never have happened (nan)."""
    if not math.isfinite(first_command_s):
        return "no motor command"
    if not math.isfinite(startup_s):
        return f"first motor command {first_command_s:.1f} s after launch, never moved"
    return f"first motor command {first_command_s:.1f} s, first move {startup_s:.1f} s after launch"


def _safety_text(violations: list[str]) -> str:
    return "ok" if not violations else f"{len(violations)} violations, first: {violations[0]}"


def _table(rows: list[tuple[str, str]]) -> str:
    """Summary rows as an aligned two-column table."""
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)
