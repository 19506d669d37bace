"""The thesis scenario on the robot's own process topology: CPU per process and frame -> motor latency.

Runs `reach_goal` (missions/reach_goal.yaml) in the lab world with SLAM pose, as `sk8o sim --processes`
does: every node its own OS process in real time (`sk8o router` on a free loopback port, `sk8o record`,
`sk8o node sim --motor-link lcm` as camera and motor board, `sk8o node bridge|arbiter|slam|perception|
executive`), the simulator receiving the bridge's motion_ref_t over real LCM. Each run is
`DistributedRun(DistributedConfig(...)).run()`; its summary gives the CPU per process, frame -> motor
latency, frames published and skipped per consumer, executive tick overruns, start-up times, result,
contacts and safety.

The latency is then taken apart from the run's recording, per camera frame stamp (the first message
that carries each stamp; every clock is this machine's wall clock):
- camera:     sim/truth   recorder log time - stamp       (render, frame publish; the frame itself is
              not recorded, its sim/truth twin has the same stamp and follows it on the bus)
- slam/pose:  recorder log time - msg.timestamp          (camera + frame transport + SLAM + pose transport)
- cmd/auto:   recorder log time - msg.frame_stamp        (... + executive wait and tick)
- cmd/motors: msg.timestamp - msg.frame_stamp            (... + arbiter; the summary's frame -> motor)
and the increments between them over the frames that have all four say which process the time goes to.
The recorder's log times include its own receive delay (cmd/motors is timed on the arbiter's clock,
so the arbiter increment can come out below zero for a single frame).

This machine has 2 cores and other work on it shows in every figure; the load average is printed.
Run: python3 benchmarks/distributed.py [--resolution WxH] [--runs N] [--seed N] [--out DIR]
The whole benchmark stays within 10 minutes; the last line carries the headline figures and their goals.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from common.recording import RecordingError, read_messages  # noqa: E402
from robot.distributed import DistributedConfig, DistributedRun, DistributedSummary  # noqa: E402
from robot.topology import ROLES  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
MISSION = REPO / "missions" / "reach_goal.yaml"
WORLD = "lab"
GOAL_P99_MS = 66.0  # one frame period at 15 Hz, less a little
GOAL_DROPPED_PCT = 2.0
BUDGET_S = 560.0  # every run, its teardown and the analysis: under 10 minutes in all
TEARDOWN_RESERVE_S = 40.0  # start-up before the mission clock's max, the ordered stop, reading the MCAP
MIN_RUN_S = 90.0  # do not start a run with less than this left in the budget
STAGES = ("camera", "slam/pose", "cmd/auto", "cmd/motors")
INCREMENTS = (("camera", None, "camera"), ("slam", "camera", "slam/pose"),
              ("executive", "slam/pose", "cmd/auto"), ("arbiter", "cmd/auto", "cmd/motors"))
WHAT = {"camera": "sim: render + frame publish",
        "slam": "frame transport + SLAM's wait and track + pose transport",
        "executive": "executive's wait for its tick + tick + cmd/auto transport",
        "arbiter": "arbiter's pass-through (its clock against the recorder's)"}


@dataclass
class Stages:
    """Per camera frame stamp (ns): the delay (ms) at which each stage's first message carried it."""

    by_stage: dict[str, dict[int, float]] = field(default_factory=lambda: {s: {} for s in STAGES})
    frames: int = 0  # sim/truth messages (one per camera frame)
    slam_first_frame: int = -1  # index of the first frame SLAM answered (0: the first one published)
    slam_poses: int = 0

    def values(self, stage: str) -> np.ndarray:
        return np.array(list(self.by_stage[stage].values()), dtype=float)

    def increments(self) -> dict[str, np.ndarray]:
        s = self.by_stage
        common = [f for f in s["cmd/motors"] if all(f in s[k] for k in STAGES)]
        out = {}
        for name, before, after in INCREMENTS:
            out[name] = np.array([s[after][f] - (s[before][f] if before else 0.0) for f in common], dtype=float)
        return out


def read_stages(path: Path) -> Stages:
    st = Stages()
    truth_stamps: list[int] = []
    slam_first = math.inf
    for rec in read_messages(path, topics=["sim/truth", "slam/pose", "slam/tracking", "cmd/auto", "cmd/motors"]):
        msg = rec.try_decode()
        if msg is None:
            continue
        if rec.topic == "sim/truth":
            stamp = msg.timestamp.ToNanoseconds()
            truth_stamps.append(stamp)
            st.by_stage["camera"].setdefault(stamp, (rec.log_time_ns - stamp) / 1e6)
        elif rec.topic in ("slam/pose", "slam/tracking"):
            stamp = msg.timestamp.ToNanoseconds()
            slam_first = min(slam_first, stamp)
            if rec.topic == "slam/pose":
                st.slam_poses += 1
                st.by_stage["slam/pose"].setdefault(stamp, (rec.log_time_ns - stamp) / 1e6)
        elif msg.HasField("frame_stamp"):  # cmd/auto, cmd/motors
            frame = msg.frame_stamp.ToNanoseconds()
            at = rec.log_time_ns if rec.topic == "cmd/auto" else msg.timestamp.ToNanoseconds()
            st.by_stage[rec.topic].setdefault(frame, (at - frame) / 1e6)
    st.frames = len(truth_stamps)
    if math.isfinite(slam_first):
        st.slam_first_frame = sum(1 for s in truth_stamps if s < slam_first)
    return st


@dataclass
class RunResult:
    index: int
    seed: int
    wall_s: float
    summary: DistributedSummary | None = None
    stages: Stages | None = None
    error: str = ""


def pct(values: np.ndarray, q: float) -> float:
    return float(np.percentile(values, q)) if len(values) else math.nan


def one_run(index: int, seed: int, width: int, height: int, out: Path, max_time_s: float) -> RunResult:
    record = out / f"run{index}.mcap"
    cfg = DistributedConfig(mission=MISSION, record=record, world=WORLD, seed=seed, width=width, height=height,
                            max_time_s=max_time_s)
    t0 = time.monotonic()
    try:
        summary = DistributedRun(cfg).run()
    except RuntimeError as exc:  # a process that did not come up, an unreadable recording
        return RunResult(index, seed, time.monotonic() - t0, error=str(exc))
    result = RunResult(index, seed, time.monotonic() - t0, summary)
    try:
        result.stages = read_stages(record)
    except RecordingError as exc:
        result.error = f"stage attribution: {exc}"
    return result


def fmt(v: float, spec: str = ".1f") -> str:
    return format(v, spec) if math.isfinite(v) else "-"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", default="640x480", metavar="WxH",
                        help="simulated camera resolution (default 640x480, the thesis')")
    parser.add_argument("--runs", type=int, default=1, help="missions, one after the other (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="simulator seed of the first run; run k uses seed+k-1 "
                        "(default 0)")
    parser.add_argument("--max-time", type=float, default=240.0, metavar="S",
                        help="a run's time limit from launch (default 240 s; less when the 10-minute budget "
                        "has less left)")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="recordings and logs (default runs/distributed-<time>/)")
    args = parser.parse_args()
    try:
        width, height = (int(v) for v in args.resolution.lower().split("x"))
    except ValueError:
        parser.error(f"--resolution {args.resolution!r} is not WIDTHxHEIGHT, e.g. 640x480")
    if width < 64 or height < 48 or width * 3 != height * 4:
        parser.error(f"--resolution {width}x{height} must be 4:3 and at least 64x48")
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    out = args.out or REPO / "runs" / f"distributed-{time.strftime('%Y%m%d-%H%M%S')}"
    out.mkdir(parents=True, exist_ok=True)

    t_start = time.monotonic()
    load_before = os.getloadavg()
    print(f"{MISSION.name} in world {WORLD}, {width}x{height}, SLAM pose, every node its own process, real time; "
          f"{args.runs} run(s) from seed {args.seed}", flush=True)
    results: list[RunResult] = []
    for k in range(1, args.runs + 1):
        left = BUDGET_S - (time.monotonic() - t_start)
        if left < MIN_RUN_S:
            print(f"run {k}: not started, {left:.0f} s left of the {BUDGET_S:.0f} s budget", flush=True)
            break
        max_time = min(args.max_time, left - TEARDOWN_RESERVE_S)
        r = one_run(k, args.seed + k - 1, width, height, out, max_time)
        results.append(r)
        if r.summary is None:
            print(f"run {k} (seed {r.seed}): did not run: {r.error}", flush=True)
        else:
            s = r.summary
            print(f"run {k} (seed {r.seed}): {s.result} ({s.reason[:80]}) in {r.wall_s:.0f} s"
                  + (f"; {r.error}" if r.error else ""), flush=True)
    load_after = os.getloadavg()
    pairs = [(r, r.summary) for r in results if r.summary is not None]
    done = [r for r, _ in pairs]
    summaries = [s for _, s in pairs]

    # --- per run ----------------------------------------------------------------------------------
    print()
    print(f"{'run':>3} {'seed':>4} {'result':<10} {'wall s':>6} {'path m':>6} {'to goal':>7} {'clear m':>7} "
          f"{'contact':>7} {'unsafe':>6} {'replans':>7} {'overruns':>8}")
    for r in results:
        if r.summary is None:
            print(f"{r.index:>3} {r.seed:>4} {'error':<10} {r.wall_s:>6.0f}  {r.error[:80]}")
            continue
        s = r.summary
        print(f"{r.index:>3} {r.seed:>4} {s.result:<10} {s.time_s:>6.1f} {s.path_length_m:>6.2f} "
              f"{fmt(s.distance_to_goal_m, '.2f'):>7} {fmt(s.min_clearance_m, '.2f'):>7} {s.contacts:>7} "
              f"{len(s.safety_violations):>6} {s.replans:>7} {s.tick_overruns:>8}")
    for r, s in pairs:
        if s.safety_violations:
            print(f"  run {r.index} first safety violation: {s.safety_violations[0]}")
        if s.contacts:
            print(f"  run {r.index} contact: {s.contact_obstacle or 'an obstacle'}")

    # --- CPU per process --------------------------------------------------------------------------
    print()
    print("CPU per process (user + system CPU time over the process's wall time; 200 % is both cores)")
    head = "".join(f" {'run ' + str(r.index):>7}" for r in done)
    print(f"{'process':<11}{head} {'mean %':>7} {'CPU s':>7} {'restarts':>8}")
    cpu_mean: dict[str, float] = {}
    for role in ROLES:
        figs = [next((p for p in s.processes if p.role == role), None) for s in summaries]
        if not any(figs):
            continue
        vals = [f.cpu_percent for f in figs if f is not None]
        cpu_mean[role] = float(np.mean(vals))
        cols = "".join(f" {fmt(f.cpu_percent, '.1f') if f else '-':>7}" for f in figs)
        print(f"{role:<11}{cols} {cpu_mean[role]:>7.1f} {sum(f.cpu_s for f in figs if f):>7.1f} "
              f"{sum(f.restarts for f in figs if f):>8}")
    totals = "".join(f" {sum(p.cpu_percent for p in s.processes):>7.1f}" for s in summaries)
    print(f"{'all':<11}{totals} {sum(cpu_mean.values()):>7.1f}")
    print(f"(load average {load_before[0]:.2f} before, {load_after[0]:.2f} after; {os.cpu_count()} cores)")

    # --- latency, frames, start-up ----------------------------------------------------------------
    print()
    print(f"{'run':>3} {'f->m p50':>8} {'p99':>7} {'max':>7} {'samples':>7} {'published':>9} {'slam skip':>9} "
          f"{'perc skip':>9} {'dropped %':>9} {'slam 1st':>8} {'1st cmd s':>9} {'1st move s':>10}")
    latencies: list[np.ndarray] = []
    for r, s in pairs:
        lat = r.stages.values("cmd/motors") if r.stages else np.array([])
        latencies.append(lat)
        first = r.stages.slam_first_frame if r.stages else -1
        print(f"{r.index:>3} {fmt(s.latency_ms['p50']):>8} {fmt(s.latency_ms['p99']):>7} {fmt(s.latency_ms['max']):>7} "
              f"{s.latency_samples:>7} {s.frames_published:>9} {s.frames_skipped.get('slam', 0):>9} "
              f"{s.frames_skipped.get('perception', 0):>9} {s.dropped_percent:>9.1f} {first:>8} "
              f"{fmt(s.first_command_s):>9} {fmt(s.startup_s):>10}")
    print("(f->m: frame stamp -> the first cmd/motors that carries it, ms; skip: frames between two a consumer "
          "processed that it never processed; dropped: the worse consumer's skips over the frames published; "
          "slam 1st: frames published before the first one SLAM answered, from the recording; start-up from "
          "launch)")

    # --- stage attribution ------------------------------------------------------------------------
    print()
    print("latency by stage, per camera frame (ms after the frame's stamp; the first message carrying each stamp)")
    print(f"{'stage':<11} {'measured as':<40} {'frames':>6} {'p50':>7} {'p99':>7} {'max':>7}")
    measured = {"camera": "sim/truth log time - stamp", "slam/pose": "slam/pose log time - timestamp",
                "cmd/auto": "cmd/auto log time - frame_stamp", "cmd/motors": "cmd/motors timestamp - frame_stamp"}
    pooled = {st: np.concatenate([r.stages.values(st) for r in done if r.stages] or [np.array([])])
              for st in STAGES}
    for st in STAGES:
        v = pooled[st]
        print(f"{st:<11} {measured[st]:<40} {len(v):>6} {fmt(pct(v, 50)):>7} {fmt(pct(v, 99)):>7} "
              f"{fmt(float(v.max()) if len(v) else math.nan):>7}")
    incs: dict[str, list[np.ndarray]] = {name: [] for name, _, _ in INCREMENTS}
    for r in done:
        if r.stages:
            for name, v in r.stages.increments().items():
                incs[name].append(v)
    inc = {name: np.concatenate(v) if v else np.array([]) for name, v in incs.items()}
    n_common = len(inc["camera"])
    print()
    print(f"increments over the {n_common} frames that reached the motors with every stage recorded")
    print(f"{'process':<10} {'p50':>7} {'p99':>7}  what")
    for name, _, _ in INCREMENTS:
        v = inc[name]
        print(f"{name:<10} {fmt(pct(v, 50)):>7} {fmt(pct(v, 99)):>7}  {WHAT[name]}")

    # --- headline ---------------------------------------------------------------------------------
    lat = np.concatenate(latencies) if latencies else np.array([])
    p50, p99 = pct(lat, 50), pct(lat, 99)
    published = sum(s.frames_published for s in summaries)
    worst_skipped = sum(max(s.frames_skipped.get(c, 0) for c in ("slam", "perception")) for s in summaries)
    dropped = 100.0 * worst_skipped / published if published else math.nan
    successes = sum(s.success for s in summaries)
    contacts = sum(s.contacts for s in summaries)
    hog = max(cpu_mean, key=lambda k: cpu_mean[k]) if cpu_mean else "-"
    hog_pct = cpu_mean.get(hog, math.nan)
    print()
    if n_common:
        slowest = max(inc, key=lambda k: pct(inc[k], 50))
        total = inc["camera"] + inc["slam"] + inc["executive"] + inc["arbiter"]  # = cmd/motors, per frame
        share = 100.0 * pct(inc[slowest], 50) / pct(total, 50)
        slowest99 = max(inc, key=lambda k: pct(inc[k], 99))
        print(f"The latency goes to {slowest}: {pct(inc[slowest], 50):.1f} ms of the median frame's "
              f"{pct(total, 50):.1f} ms (~{share:.0f} %); its p99 increment is the largest too"
              if slowest99 == slowest else
              f"The median latency goes to {slowest} ({pct(inc[slowest], 50):.1f} ms, ~{share:.0f} % of the "
              f"median frame's); the tail to {slowest99} (p99 increment {pct(inc[slowest99], 99):.1f} ms)")
        print(f"The process using the most CPU is {hog} ({hog_pct:.0f} % of a core); {len(done)} run(s), "
              f"{time.monotonic() - t_start:.0f} s in all; recordings and logs in {out}")
    else:
        print(f"no frame reached the motors with every stage recorded; recordings and logs in {out}")
    print(f"distributed frame->motor p50 {fmt(p50, '.0f')} ms p99 {fmt(p99, '.0f')} ms (goal p99 <= "
          f"{GOAL_P99_MS:.0f}) | dropped {fmt(dropped, '.1f')} % (goal <= {GOAL_DROPPED_PCT:.0f}) | success "
          f"{successes}/{args.runs} | contacts {contacts} (goal 0) | bottleneck: {hog} {fmt(hog_pct, '.0f')}%")


if __name__ == "__main__":
    main()
