"""SLAM backends side by side on the simulator's lab drives at 640x480: ATE, lost frames, ms/frame.

The default backend runs with OpenCV limited to one thread (the issue's "one core" goal).
ORB-SLAM3 (optional, GPL-3) runs when pyorbslam3 is installed, with a vocabulary built here from
a separate simulated drive (seed 1), since sk8o never downloads one; its own mapping and loop
threads keep running in the background, so its ms/frame is the tracking call only.

    python3 benchmarks/slam.py [--profiles straight_5m,spin_30dps] [--width 640]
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

from common.camera import D455_640x480
from sk8o.commands.slam_eval import evaluate, sim_frames

PROFILES = ("straight_5m", "l_4m_3m", "circle_2m", "spin_30dps")
GOAL_MS_P50 = 30.0
GOAL_ATE_M = 0.02
GOAL_ATE_RATIO = 1.5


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
    """ORB-SLAM3 prints its progress from C++; keep it out of the table."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--profiles", default=",".join(PROFILES))
    parser.add_argument("--width", type=int, default=640)
    args = parser.parse_args()
    profiles = [p for p in args.profiles.split(",") if p]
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

    rows = []
    times_ms: dict[str, list[float]] = {name: [] for name, _ in backends}
    for profile in profiles:
        frames = sim_frames("lab", profile, width=args.width)
        for name, config in backends:
            threads = cv2.getNumThreads()
            if name == "orb":
                cv2.setNumThreads(1)
            try:
                with _quiet_native_stdout(name == "orbslam3"):
                    report = evaluate(frames, intrinsics, name, config)
            finally:
                cv2.setNumThreads(threads)
            rows.append((profile, report))
            times_ms[name].append(report.ms_p50)
        del frames

    header = f"{'sequence':<13} {'backend':<9} {'frames':>6} {'lost':>5} {'reloc':>5} {'loops':>5} " \
             f"{'ATE cm':>7} {'RPE mm':>7} {'p50 ms':>7} {'p95 ms':>7}"
    print(header)
    print("-" * len(header))
    for profile, r in rows:
        print(f"{profile:<13} {r.backend:<9} {r.frames:>6} {r.frames_lost:>5} {r.relocalisations:>5} "
              f"{r.loop_closures:>5} {r.ate_rmse_m * 100:>7.2f} {r.rpe_trans_m * 1000:>7.2f} "
              f"{r.ms_p50:>7.1f} {r.ms_p95:>7.1f}")

    orb = [r for _, r in rows if r.backend == "orb"]
    orb_p50 = float(np.median(times_ms["orb"]))
    worst_ate = max(r.ate_rmse_m for r in orb)
    lost = sum(r.frames_lost for r in orb)
    headline = (f"slam orb p50 {orb_p50:.1f} ms/frame 1 thread (goal <= {GOAL_MS_P50:.0f}) | "
                f"worst ATE {worst_ate * 100:.2f} cm (goal < {GOAL_ATE_M * 100:.0f}) | lost {lost} frames (goal 0)")
    if "orbslam3" in times_ms:
        o3 = {p: r for p, r in rows if r.backend == "orbslam3"}
        ratios = [r.ate_rmse_m / o3[p].ate_rmse_m for p, r in rows if r.backend == "orb" and o3[p].ate_rmse_m > 0]
        headline += (f" | ATE orb/orbslam3 worst {max(ratios):.2f}x (goal <= {GOAL_ATE_RATIO}) | "
                     f"orbslam3 p50 {float(np.median(times_ms['orbslam3'])):.1f} ms, "
                     f"lost {sum(r.frames_lost for r in o3.values())}")
    tmp.cleanup()
    print(headline)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
