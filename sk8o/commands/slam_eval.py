"""`sk8o slam-eval SEQUENCE`: run a SLAM backend over a sequence and score it against ground truth.

SEQUENCE is ``WORLD:PROFILE`` (a simulated drive, e.g. ``lab:circle_2m``) or an MCAP recording
holding ``camera/rgbd`` and ``sim/truth``. Prints ATE RMSE after SE(3) alignment, RPE, frames
lost, relocalisations, loop closures and ms per frame (``--json``: the same figures as one JSON
object, distances in metres), and writes TUM trajectories (estimate and truth) that
``evo_ape tum truth.tum estimate.tum --align`` scores the same way. A missing, unreadable or
non-MCAP file, or a recording without usable frames, is a one-line error with exit status 2.

Also `sk8o slam-vocab SEQUENCE... -o orbvoc.txt`: build the ORB vocabulary ORB-SLAM3 needs from
simulated or recorded frames (nothing is downloaded).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from sk8o.busargs import positive_int
from sk8o.commands._inputs import recording_problem
from sk8o.status import StatusLine

# Start poses (world frame x m, y m, yaw rad) from which each drive profile stays clear of the
# furniture; the world's own start drives straight through the lab's desk island.
START_POSES: dict[str, dict[str, tuple[float, float, float]]] = {
    "lab": {
        "straight_5m": (0.6, 2.0, 0.0),
        "l_4m_3m": (1.5, 1.6, 0.0),
        "circle_2m": (3.6, 1.0, 0.0),
        "spin_30dps": (2.0, 3.0, 0.0),
        "spin_45dps": (2.0, 3.0, 0.0),  # the stress spin turns on the spot where spin_30dps does
    },
}

Frame = tuple[np.ndarray, np.ndarray, float, np.ndarray]  # colour RGB, depth m, stamp s, T_map_camera truth


class SequenceError(ValueError):
    """A sequence name or file that cannot be turned into frames."""


def start_pose(world_name: str, profile: str) -> tuple[float, float, float] | None:
    return START_POSES.get(world_name, {}).get(profile)


def sim_frames(world_name: str, profile: str, width: int = 640, seed: int = 0,
               max_frames: int | None = None, blank: tuple[float, float] | None = None,
               motion_blur: bool = True, progress: Callable[[int, int], None] | None = None) -> list[Frame]:
    """Frames of a simulated drive; ``blank`` = (start s, duration s) covers the camera (black, no depth).

    ``progress(k, n)`` is called after frame k of n is rendered.
    """
    from common.camera import D455_640x480
    from sim.profiles import DRIVES, generate_sequence
    from sim.world import load_world

    if profile not in DRIVES:
        raise SequenceError(f"unknown drive profile {profile!r}; choose one of {sorted(DRIVES)}")
    intrinsics = D455_640x480 if width == 640 else D455_640x480.scaled(width, width * 3 // 4)
    world = load_world(world_name)
    total = sim_frame_count(profile, max_frames)
    frames: list[Frame] = []
    for frame, T_truth in generate_sequence(world, profile, intrinsics, seed=seed, max_frames=max_frames,
                                            start_pose=start_pose(world.name, profile),
                                            motion_blur=motion_blur):
        stamp_s = frame.stamp_ns * 1e-9
        colour, depth_m = frame.colour, frame.depth_m
        if blank is not None and blank[0] <= stamp_s < blank[0] + blank[1]:
            colour = np.zeros_like(colour)
            depth_m = np.zeros_like(depth_m)
        frames.append((colour, depth_m, stamp_s, T_truth))
        if progress is not None:
            progress(len(frames), total)
    return frames


def sim_frame_count(profile: str, max_frames: int | None = None, rate_hz: float = 15.0) -> int:
    """How many frames ``generate_sequence`` yields for a profile (its whole drive at ``rate_hz``)."""
    from sim.profiles import DRIVES

    n = int(math.floor(DRIVES[profile].duration_s * rate_hz)) + 1
    return n if max_frames is None else min(n, max_frames)


def mcap_frames(path: str | Path) -> tuple[list[Frame], Any]:
    """Frames of a recording, each paired with the latest ``sim/truth`` at or before it."""
    from common.camera import BadFrameError, frame_from_msg
    from common.geometry import transform_from_msg
    from common.recording import RecordingError, read_messages

    path = Path(path)
    problem = recording_problem(path)  # the reader skips what it cannot parse: a text file reads as empty
    if problem is not None:
        raise SequenceError(problem)
    truths: list[tuple[int, np.ndarray]] = []
    images: list[tuple[int, Any]] = []
    malformed = 0
    try:
        for rec in read_messages(path, topics=["*camera/rgbd", "*sim/truth"]):
            msg = rec.try_decode()
            if msg is None:
                malformed += 1
            elif rec.topic.endswith("sim/truth"):
                truths.append((rec.log_time_ns, transform_from_msg(msg.t_map_camera)))
            else:
                images.append((rec.log_time_ns, msg))
    except RecordingError as exc:
        raise SequenceError(str(exc)) from None
    skipped = f" ({malformed} malformed messages skipped)" if malformed else ""
    if not images or not truths:
        raise SequenceError(f"{path}: nothing to score: slam-eval needs camera/rgbd frames and sim/truth "
                            f"poses, the recording has {len(images)} and {len(truths)}{skipped}")
    truth_times = np.array([t for t, _ in truths])
    frames: list[Frame] = []
    intrinsics = None
    before_truth = bad = 0
    for log_ns, msg in images:
        k = int(np.searchsorted(truth_times, log_ns, side="right")) - 1
        if k < 0:
            before_truth += 1
            continue
        try:
            frame = frame_from_msg(msg)
        except BadFrameError:
            bad += 1
            continue
        intrinsics = frame.intrinsics
        frames.append((frame.colour, frame.depth_m, frame.stamp_ns * 1e-9, truths[k][1]))
    if not frames:
        raise SequenceError(f"{path}: no usable frames: of {len(images)} camera/rgbd frames {before_truth} "
                            f"come before the first sim/truth pose and {bad} are malformed{skipped}")
    return frames, intrinsics


def load_sequence(text: str, width: int = 640, seed: int = 0, max_frames: int | None = None,
                  blank: tuple[float, float] | None = None,
                  progress: Callable[[int, int], None] | None = None) -> tuple[list[Frame], Any, str]:
    """Frames, intrinsics and a file-name-safe label for ``WORLD:PROFILE`` or ``file.mcap``.

    An existing file is read as a recording whatever its name, so a wrong file says what it is not.
    """
    from common.camera import D455_640x480

    if text.lower().endswith(".mcap") or Path(text).is_file():
        frames, intrinsics = mcap_frames(text)
        return frames[:max_frames] if max_frames else frames, intrinsics, Path(text).stem
    if ":" not in text:
        raise SequenceError(f"sequence {text!r} must be WORLD:PROFILE (e.g. lab:circle_2m) or a .mcap file")
    world, profile = text.split(":", 1)
    frames = sim_frames(world, profile, width, seed, max_frames, blank, progress=progress)
    if not frames:
        raise SequenceError(f"sequence {text!r} produced no frames")
    intrinsics = D455_640x480 if width == 640 else D455_640x480.scaled(width, width * 3 // 4)
    return frames, intrinsics, f"{world}_{profile}"


def evaluate(frames: list[Frame], intrinsics: Any, backend: str = "orb",
             config: dict[str, Any] | None = None, progress: Callable[[int, int], None] | None = None):
    """Run one backend over the frames; returns a :class:`perception.slam.evaluate.SequenceReport`.

    ``progress(k, n)`` is called before frame k of n is tracked.
    """
    from perception.slam.evaluate import run_sequence
    from perception.slam.factory import make_tracker

    tracker = make_tracker(backend, config, intrinsics=intrinsics)
    try:
        return run_sequence(tracker, _reporting(frames, progress), backend)
    finally:
        close = getattr(tracker, "close", None)
        if close is not None:
            close()


def _reporting(frames: list[Frame], progress: Callable[[int, int], None] | None) -> Iterator[Frame]:
    for k, frame in enumerate(frames, start=1):
        if progress is not None:
            progress(k, len(frames))
        yield frame


def _load_config(path: str | None) -> dict[str, Any]:
    if not path:
        return {}
    import yaml

    try:
        data = yaml.safe_load(Path(path).read_text()) or {}
    except FileNotFoundError:
        raise SequenceError(f"{path}: no such backend config file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SequenceError(f"{path}: cannot read the backend config: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        raise SequenceError(f"{path}{where}: not YAML: {getattr(exc, 'problem', None) or exc}") from None
    if not isinstance(data, dict):
        raise SequenceError(f"{path}: the backend config must be a mapping of settings")
    return data


def _parse_blank(text: str | None) -> tuple[float, float] | None:
    if not text:
        return None
    try:
        start, duration = (float(v) for v in text.split(":"))
    except ValueError:
        raise SequenceError(f"--blank expects START_S:DURATION_S (e.g. 5:1), got {text!r}") from None
    return start, duration


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("slam-eval", help="score a SLAM backend on a simulated drive or a recording",
                       description=__doc__.split("\n\n")[0] + " " + __doc__.split("\n\n")[1],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sequence", help="WORLD:PROFILE (profiles: straight_5m, l_4m_3m, circle_2m, "
                   "spin_30dps, and spin_45dps beyond the thesis' turn rate) or a .mcap recording with "
                   "camera/rgbd and sim/truth")
    p.add_argument("--backend", default="orb", choices=["orb", "orbslam3"], help="tracker (default orb)")
    p.add_argument("--config", default=None, help="YAML mapping of backend settings")
    p.add_argument("--vocabulary", default=None, help="ORB vocabulary for the orbslam3 backend")
    p.add_argument("--width", type=positive_int, default=640, help="simulated image width, 4:3 (default 640)")
    p.add_argument("--frames", type=positive_int, default=None, help="use only the first N frames")
    p.add_argument("--seed", type=int, default=0, help="simulator seed (default 0)")
    p.add_argument("--blank", default=None, help="START_S:DURATION_S with the camera covered")
    p.add_argument("-o", "--output", default=".", help="directory for the TUM files (default .)")
    p.add_argument("--json", action="store_true",
                   help="print the results as one JSON object (distances in metres, NaN as null)")
    p.add_argument("--quiet", action="store_true",
                   help="no progress on stderr (a live line on a terminal, else a line every 5 s)")
    p.set_defaults(func=run)

    v = sub.add_parser("slam-vocab", help="build an ORB vocabulary for ORB-SLAM3 from frames",
                       description="Cluster ORB descriptors of simulated drives or recordings into a "
                       "DBoW2 text vocabulary (the ORBvoc.txt format). Nothing is downloaded.")
    v.add_argument("sequences", nargs="+", help="WORLD:PROFILE or .mcap, one or more")
    v.add_argument("-o", "--output", required=True, help="vocabulary file to write")
    v.add_argument("--every", type=positive_int, default=5, help="use every Nth frame (default 5)")
    v.add_argument("--k", type=positive_int, default=10, help="branching factor (default 10)")
    v.add_argument("--levels", type=positive_int, default=5, help="tree depth (default 5)")
    v.add_argument("--seed", type=int, default=0, help="clustering seed (default 0)")
    v.set_defaults(func=run_vocab)


def run(args: argparse.Namespace) -> int:
    """Load, track, score, write; every input error is one line and exit status 2."""
    status = None if args.quiet else StatusLine(sys.stderr)
    try:
        config = _load_config(args.config)
        if args.vocabulary:
            config["vocabulary"] = args.vocabulary
        frames, intrinsics, label = load_sequence(
            args.sequence, args.width, args.seed, args.frames, _parse_blank(args.blank),
            progress=_shower(status, f"{args.sequence}: rendering frame"))
    except (SequenceError, ValueError, OSError) as exc:
        return _fail(status, exc)
    from perception.slam.types import SlamBackendUnavailable

    try:
        report = evaluate(frames, intrinsics, args.backend, config,
                          progress=_shower(status, f"{args.backend}: tracking frame"))
    except (SlamBackendUnavailable, ValueError) as exc:
        return _fail(status, exc)
    _clear(status)
    out = Path(args.output)
    estimate_path = out / f"{label}_{args.backend}_estimate.tum"
    truth_path = out / f"{label}_truth.tum"
    try:
        out.mkdir(parents=True, exist_ok=True)
        report.write_tum(estimate_path, truth_path)
    except OSError as exc:
        print(f"sk8o slam-eval: cannot write the TUM files to {out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report_dict(report, args.sequence, estimate_path, truth_path)))
    else:
        print(format_report(report, args.sequence, estimate_path, truth_path))
    return 0


def _shower(status: StatusLine | None, what: str) -> Callable[[int, int], None] | None:
    """A progress callback that shows "WHAT k/n" on stderr (stdout stays the results, --json too)."""
    if status is None:
        return None
    return lambda k, n: status.update(f"{what} {k}/{n}")


def _clear(status: StatusLine | None) -> None:
    if status is not None:
        status.done()


def _fail(status: StatusLine | None, exc: Exception) -> int:
    _clear(status)
    print(f"sk8o slam-eval: {exc}", file=sys.stderr)
    return 2


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def report_dict(report: Any, sequence: str, estimate_path: Path, truth_path: Path) -> dict[str, Any]:
    """The figures of the text report, machine-readable: metres and degrees at full precision."""
    return {
        "sequence": sequence, "backend": report.backend,
        "frames": report.frames, "frames_tracked": report.frames_tracked, "frames_lost": report.frames_lost,
        "relocalisations": report.relocalisations, "loop_closures": report.loop_closures,
        "ate_rmse_m": _finite(report.ate_rmse_m), "rpe_trans_m": _finite(report.rpe_trans_m),
        "rpe_rot_deg": _finite(report.rpe_rot_deg),
        "ms_per_frame_p50": _finite(report.ms_p50), "ms_per_frame_p95": _finite(report.ms_p95),
        "estimate_tum": str(estimate_path), "truth_tum": str(truth_path),
    }


def _or_na(value: float, text: str) -> str:
    return text if math.isfinite(value) else "n/a (too few tracked poses)"


def format_report(report: Any, sequence: str, estimate_path: Path, truth_path: Path) -> str:
    """The text report: ATE in cm to 0.001 and RPE in mm to 0.1 (errors here are a few mm)."""
    rpe = f"{report.rpe_trans_m * 1000:.1f} mm, {report.rpe_rot_deg:.3f} deg"
    rows = [("frames", f"{report.frames}"), ("tracked", f"{report.frames_tracked}"),
            ("lost", f"{report.frames_lost}"), ("relocalisations", f"{report.relocalisations}"),
            ("loop closures", f"{report.loop_closures}"),
            ("ATE RMSE", _or_na(report.ate_rmse_m, f"{report.ate_rmse_m * 100:.3f} cm")),
            ("RPE (1 frame)", _or_na(report.rpe_trans_m, rpe)),
            ("ms/frame p50", f"{report.ms_p50:.1f}"), ("ms/frame p95", f"{report.ms_p95:.1f}")]
    lines = [f"{sequence} with {report.backend}"]
    lines += [f"  {name:<16} {value}" for name, value in rows]
    lines.append(f"  wrote {estimate_path} and {truth_path}")
    return "\n".join(lines)


def run_vocab(args: argparse.Namespace) -> int:
    from perception.slam.vocabulary import VocabularyError, build_vocabulary, collect_descriptors, write_dbow2_text

    try:
        colours: list[np.ndarray] = []
        for text in args.sequences:
            frames, _, _ = load_sequence(text)
            colours.extend(f[0] for f in frames[:: max(1, args.every)])
        descriptors, owners = collect_descriptors(colours)
        vocabulary = build_vocabulary(descriptors, owners, k=args.k, levels=args.levels, seed=args.seed)
        path = write_dbow2_text(vocabulary, args.output)
    except (SequenceError, VocabularyError, ValueError, OSError) as exc:
        print(f"sk8o slam-vocab: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}: {vocabulary.n_words} words (k={args.k}, {args.levels} levels) "
          f"from {descriptors.shape[0]} descriptors of {len(colours)} frames")
    return 0


__all__ = ["register", "run", "run_vocab", "sim_frames", "load_sequence", "evaluate", "START_POSES",
           "start_pose", "SequenceError", "format_report", "report_dict", "sim_frame_count"]
