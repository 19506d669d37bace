"""SLAM backends side by side on the simulator's lab drives at 640x480: ATE, lost frames, ms/frame.

Each drive is rendered once and tracked at 1x, 2x and 3x the robot's motion per frame by taking
every frame, every 2nd and every 3rd (``--speeds``), since a faster robot or a dropped frame looks
to the tracker like a bigger step between images. ``spin_45dps`` (beyond the thesis' 30 deg/s)
is part of the default set for the same reason.

The default backend extracts ORB features two pyramid levels at a time (perception/slam/orb_levels.py,
bit-identical to OpenCV's single call) with OpenCV's own threads off. At 1x it is also run with one
extraction thread, side by side, as the baseline: the trajectory must be the same, only the time
changes.
ORB-SLAM3 (optional, GPL-3) runs when pyorbslam3 is installed, with a vocabulary built here from
a separate simulated drive (seed 1), since sk8o never downloads one; its own mapping and loop
threads keep running in the background, so its ms/frame is the tracking call only. It is told
the subsampled frame rate (15 Hz / speed), which its keyframe policy counts in.

    python3 benchmarks/slam.py [--profiles straight_5m,spin_30dps] [--speeds 1,2,3] [--width 640]
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from common.camera import D455_640x480, Intrinsics
from sk8o.commands.slam_eval import Frame, evaluate, sim_frames

PROFILES = ("straight_5m", "l_4m_3m", "circle_2m", "spin_30dps", "spin_45dps")
SPEEDS = (1, 2, 3)
RATE_HZ = 15.0
GOAL_MS_P50 = 15.0
GOAL_ATE_RATIO = 1.2


def _orbslam3_available() -> bool:
    try:
        import pyorbslam3  # noqa: F401
    except ImportError:
        return False
    return True


def _build_vocabulary(path: Path, width: int) -> float:
    from perception.slam.vocabulary import build_vocabulary, collect_descriptors, write_dbow2_text

    start = time.perf_counter()
    frames = sim_frames("lab", "spin_30dps", width=width, seed=1)
    descriptors, owners = collect_descriptors(f[0] for f in frames[::4])
    write_dbow2_text(build_vocabulary(descriptors, owners, k=10, levels=4), path)
    return time.perf_counter() - start


@contextlib.contextmanager
def _quiet_native_stdout(enabled: bool):
    """ORB-SLAM3 prints its progress and settings warnings from C++ (stdout and stderr); keep them
    out of the table. A Python exception still reaches the terminal: it is printed after this exits."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    devnull = os.open(os.devnull, os.O_WRONLY)
    for fd in saved:
        os.dup2(devnull, fd)
    try:
        yield
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


def _track(frames: list[Frame], intrinsics: Intrinsics, name: str, config: dict):
    threads = cv2.getNumThreads()
    if name == "orb":
        cv2.setNumThreads(1)
    try:
        with _quiet_native_stdout(name == "orbslam3"):
            return evaluate(frames, intrinsics, name, config)
    finally:
        cv2.setNumThreads(threads)


def _single_thread_baseline(frames: list[Frame], intrinsics: Intrinsics, two_threads) -> object:
    """The same drive with one extraction thread: its p50 is the baseline, its trajectory must match."""
    one = _track(frames, intrinsics, "orb", {"orb": {"threads": 1}})
    if one.ate_rmse_m != two_threads.ate_rmse_m or one.frames_lost != two_threads.frames_lost:
        raise SystemExit(f"one and two extraction threads tracked differently: ATE {one.ate_rmse_m} "
                         f"vs {two_threads.ate_rmse_m} m, lost {one.frames_lost} vs {two_threads.frames_lost}")
    return one


def _cell(report) -> str:
    if report is None:
        return f"{'-':>5} {'-':>7} {'-':>7} {'-':>7}"
    return (f"{report.frames_lost:>5} {report.ate_rmse_m * 100:>7.2f} {report.rpe_trans_m * 1000:>7.2f} "
            f"{report.ms_p50:>7.1f}")


def _ratio(orb, o3) -> float:
    if o3 is None or not o3.ate_rmse_m > 0:
        return float("nan")
    return orb.ate_rmse_m / o3.ate_rmse_m


def _print_table(rows: list[tuple[str, int, object, object]]) -> None:
    side = f"{'lost':>5} {'ATE cm':>7} {'RPE mm':>7} {'p50 ms':>7}"
    print(f"{'':<13} {'':>5} {'':>6}  {'orb':^29}  {'orbslam3':^29}")
    header = f"{'sequence':<13} {'speed':>5} {'frames':>6}  {side}  {side}  {'ATE orb/o3':>10}"
    print(header)
    print("-" * len(header))
    for profile, speed, orb, o3 in rows:
        print(f"{profile:<13} {speed:>4}x {orb.frames:>6}  {_cell(orb)}  {_cell(o3)}  "
              f"{_ratio(orb, o3):>9.2f}x")


def _headline(rows: list[tuple[str, int, object, object]], speeds: list[int], baselines: list) -> str:
    orb_p50 = float(np.median([orb.ms_p50 for _, _, orb, _ in rows]))
    lost = sum(orb.frames_lost for _, _, orb, _ in rows)
    line = f"slam orb p50 {orb_p50:.1f} ms/frame 2 threads (goal <= {GOAL_MS_P50:.0f})"
    if baselines:
        at_1x = float(np.median([orb.ms_p50 for _, speed, orb, _ in rows if speed == 1]))
        line += (f" | at 1x {at_1x:.1f} ms vs 1 thread {float(np.median([b.ms_p50 for b in baselines])):.1f} ms, "
                 "same trajectories")
    o3s = [o3 for _, _, _, o3 in rows if o3 is not None]
    if o3s:
        worst = " | ".join(f"{s}x {max(_ratio(orb, o3) for _, sp, orb, o3 in rows if sp == s):.2f}"
                           for s in speeds)
        line += f" | ATE orb/orbslam3 worst {worst} (goal <= {GOAL_ATE_RATIO})"
    else:
        worst_cm = max(orb.ate_rmse_m for _, _, orb, _ in rows) * 100
        line += f" | worst ATE {worst_cm:.2f} cm (no orbslam3 to compare)"
    line += f" | lost {lost} (goal 0)"
    if o3s:
        line += (f" | orbslam3 p50 {float(np.median([r.ms_p50 for r in o3s])):.1f} ms, "
                 f"lost {sum(r.frames_lost for r in o3s)}")
    return line


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--profiles", default=",".join(PROFILES))
    parser.add_argument("--speeds", default=",".join(str(s) for s in SPEEDS),
                        help="motion per frame as multiples of the robot's: keep every Nth frame")
    parser.add_argument("--width", type=int, default=640)
    args = parser.parse_args()
    profiles = [p for p in args.profiles.split(",") if p]
    speeds = [int(s) for s in args.speeds.split(",") if s]
    if not speeds or min(speeds) < 1:
        parser.error("--speeds takes positive integers, e.g. 1,2,3")
    intrinsics = D455_640x480 if args.width == 640 else D455_640x480.scaled(args.width, args.width * 3 // 4)

    backends: list[tuple[str, dict]] = [("orb", {})]
    tmp = tempfile.TemporaryDirectory(prefix="sk8o-slam-bench-")
    if _orbslam3_available():
        vocab = Path(tmp.name) / "orbvoc.txt"
        seconds = _build_vocabulary(vocab, args.width)
        print(f"ORB-SLAM3 vocabulary built from lab:spin_30dps seed 1 in {seconds:.1f} s")
        backends.append(("orbslam3", {"vocabulary": str(vocab)}))
    else:
        print("pyorbslam3 not installed: ORB-SLAM3 column skipped (pip install 'sk8o[orbslam3]')")

    rows: list[tuple[str, int, object, object]] = []
    baselines = []
    for profile in profiles:
        frames = sim_frames("lab", profile, width=intrinsics.width)
        for speed in speeds:
            subsampled = frames[::speed]
            reports = {}
            for name, config in backends:
                if name == "orbslam3":
                    config = {**config, "fps": RATE_HZ / speed}
                reports[name] = _track(subsampled, intrinsics, name, config)
            rows.append((profile, speed, reports["orb"], reports.get("orbslam3")))
            if speed == 1:
                baselines.append(_single_thread_baseline(subsampled, intrinsics, reports["orb"]))
                print(f"{profile}: orb p50 {reports['orb'].ms_p50:.1f} ms with 2 extraction threads, "
                      f"{baselines[-1].ms_p50:.1f} ms with 1", flush=True)
        del frames

    tmp.cleanup()
    _print_table(rows)
    print(_headline(rows, speeds, baselines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
