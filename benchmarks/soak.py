"""Fault-injection soak: long simulated missions on the real multi-process stack, with faults.

Each run starts, on an isolated bus (no scouting, a Zenoh router on a free loopback port, every node a
client of it), `sk8o router`, `sk8o record`, `sk8o node sim --world lab` (real time: the world and
the motor board), `sk8o node slam`, `sk8o node perception`, `sk8o node arbiter` and
`sk8o node executive missions/reach_goal.yaml` (a lab goal per run), each a process of its own, and
injects faults at random until the mission ends or the run's time budget is spent:

- kill: SIGKILL slam / perception / executive / arbiter, restart it 0.5-3 s later (SLAM is killed
  while the robot moves when it can be, to measure the time from the kill to zero motors);
- delay: SIGSTOP a node (or the router: the network path) for 0.2-1.5 s, then SIGCONT;
- drop: SIGKILL the router and restart it 0.3-2 s later (every link down, then reconnected);
- duplicate / reorder / garbage / wrong_type / future_stamp: a chaos Zenoh session on the same bus
  re-publishes captured real messages (same envelope; older ones out of order; +30 s stamps), random
  bytes with the topic's encoding, and valid messages of another type;
- clock skew: perception restarted with `--clock-offset` beyond the 0.5 s tolerance (+-2 s) for
  8-20 s; every other run perception runs +-0.3 s off from its start (within the tolerance).

Never the sim (the physical world) nor the recorder (the measuring instrument). After each run the
nodes are stopped with SIGTERM, and the MCAP recording is audited with skills.safety_rules
(SafetyAuditor over every cmd/motors, after removing the chaos node's own messages), its sequence
gaps per (sender, topic) counted (a restarted node's new stream is not a loss; gaps while the router
was down are injected drops, listed apart), and every process's stderr grepped for tracebacks.

The auditor judges pose age on the recorder's receive times; each finding is kept and explained from
the recording: "recorded late" (the pose was fresh when the arbiter sent the command, the recorder got
it late, e.g. behind a stopped router), "receipt-time gate" (the pose's data stamp was over 0.3 s old
at send time but it had been received less than 0.3 s before: the arbiter gates on receipt),
"tracking without pose" (no pose for over 0.3 s, but slam/tracking OK kept coming), "stale at send".

Run: python3 benchmarks/soak.py [--minutes M] [--seed N] [--resolution WxH] [--out DIR]
The last line carries the headline figures and their goals.
"""

from __future__ import annotations

import argparse
import collections
import logging
import random
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _soak_kit import (  # noqa: E402
    CHAOS_KINDS,
    WRONG_POSE_M,
    Chaos,
    Liveliness,
    Proc,
    RunAnalysis,
    analyse_recording,
    kill_leftovers,
    sk8o_cmd,
    wait_for_subscriber,
)

from bus import Bus, BusConfig, Node  # noqa: E402
from bus.config import free_tcp_endpoint  # noqa: E402
from bus_schemas import sk8o_msgs_pb2 as m  # noqa: E402
from bus_schemas.registry import TOPICS  # noqa: E402
from common.clock import FUTURE_STAMP_TOLERANCE_S  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
MISSION = "missions/reach_goal.yaml"
# Map-frame goals in the lab (sim/worlds/lab.yaml goals, minus the start (1, 3)): 30-40 s drives.
GOALS = {"window_desk": (5.4, 1.6), "cabinet_corner": (5.8, -1.4), "whiteboard_side": (5.6, 0.9)}
NODES = ("sim", "slam", "perception", "arbiter", "executive")
KILLABLE = ("slam", "perception", "executive", "arbiter")
PAUSABLE = ("slam", "perception", "executive", "arbiter", "router")
SKEW_NODE = "perception"
WITHIN_S = 0.3  # within FUTURE_STAMP_TOLERANCE_S: accepted, skew warnings expected
BEYOND_S = 2.0  # beyond it: the node's messages (or its inputs) are dropped by live receivers
# Recorded: every topic but the camera frames (about 5 MB/s at 320x240 that this 2-core machine
# would spend compressing); the frames are the sim's output, not a decision.
RECORDED = [t for t in TOPICS if t != "camera/rgbd"]
# One deck of faults, drawn in a random order and reshuffled when empty, so every kind comes up
# within ~15 faults: each killable node once, three random delays, one router drop, one clock skew
# and each chaos kind once.
FAULT_KINDS = ("kill", "delay", "drop", "skew", *CHAOS_KINDS)
DECK = ([("kill", r) for r in KILLABLE] + [("delay", None)] * 3 + [("drop", None), ("skew", None)]
        + [(k, None) for k in CHAOS_KINDS])
STOP_GRACE_S = 10.0
TEARDOWN_RESERVE_S = 15.0  # stopping the nodes, the recorder's last flush, the audit


@dataclass
class Fault:
    t: float  # wall seconds since the run started
    kind: str  # table row, e.g. "kill slam", "garbage"
    detail: str


@dataclass
class Run:
    index: int
    goal_name: str
    goal: tuple[float, float]
    skew_start_s: float
    dir: Path
    started: float = 0.0
    wall_s: float = 0.0
    faults: list[Fault] = field(default_factory=list)
    procs: list[Proc] = field(default_factory=list)
    outages: list[tuple[int, int]] = field(default_factory=list)
    slam_kills: list[int] = field(default_factory=list)
    analysis: RunAnalysis | None = None
    harness_errors: list[str] = field(default_factory=list)
    ended_by: str = ""
    startup_s: float = 0.0
    teardown_s: float = 0.0


class Stack:
    """The processes of one run and the soak's own sessions on their bus."""

    def __init__(self, run: Run, args: argparse.Namespace, rng: random.Random) -> None:
        self.run = run
        self.args = args
        self.rng = rng
        self.endpoint = free_tcp_endpoint()
        self.procs: dict[str, Proc] = {}
        self.instances: collections.Counter = collections.Counter()
        self.offsets = {name: 0.0 for name in NODES}
        self.offsets[SKEW_NODE] = run.skew_start_s
        self.logdir = run.dir / "logs"
        self.logdir.mkdir(parents=True, exist_ok=True)
        self.recording = run.dir / "recording.mcap"
        self.bus: Bus | None = None
        self.live: Liveliness | None = None
        self.chaos: Chaos | None = None
        self.monitor: Node | None = None
        self.mission_done = threading.Event()
        self.final_status: m.MissionStatus | None = None
        self.last_moving_mono = 0.0
        self.last_motor_mono = 0.0

    # --- processes ------------------------------------------------------------------------------
    def _bus_args(self) -> list[str]:
        return ["--mode", "client", "--connect", self.endpoint, "--no-scouting"]

    def argv(self, role: str) -> list[str]:
        w, h = self.args.width, self.args.height
        off = self.offsets.get(role, 0.0)
        clock = ["--clock-offset", f"{off:g}"] if off else []
        if role == "router":
            return sk8o_cmd("router", "--listen", self.endpoint)
        if role == "recorder":
            return sk8o_cmd("record", "-o", str(self.recording), "--topics", *RECORDED, *self._bus_args())
        if role == "sim":
            return sk8o_cmd("node", "sim", "--world", "lab", "--seed", str(self.run.index), "--width", str(w),
                            "--height", str(h), *self._bus_args())
        if role == "executive":
            gx, gy = self.run.goal
            return sk8o_cmd("node", "executive", MISSION, "--set", f"goal.x={gx}", "--set", f"goal.y={gy}",
                            *self._bus_args(), *clock)
        return sk8o_cmd("node", role, *self._bus_args(), *clock)

    def start(self, role: str, wait: bool = True) -> Proc:
        self.instances[role] += 1
        proc = Proc(role, self.instances[role], self.argv(role), self.logdir)
        self.procs[role] = proc
        self.run.procs.append(proc)
        if wait:
            self.wait_up(role)
        return proc

    def wait_up(self, role: str, timeout_s: float = 60.0) -> None:
        proc = self.procs[role]
        deadline = time.monotonic() + timeout_s
        if role == "router":
            while not any("listening" in line for line in proc.stdout_lines()):
                if not proc.alive() or time.monotonic() > deadline:
                    raise RuntimeError(f"{proc.label} did not start ({proc.stderr_path})")
                time.sleep(0.05)  # polling the router's own "listening" line
            return
        name = "recorder" if role == "recorder" else role
        if not self.live.wait(name, True, timeout_s):
            raise RuntimeError(f"{proc.label}: no liveliness token within {timeout_s:g} s ({proc.stderr_path})")
        if role == "recorder" and not wait_for_subscriber(self.bus, "soak/probe", timeout_s):
            raise RuntimeError("the recorder never subscribed")

    # --- the soak's sessions --------------------------------------------------------------------
    def open_sessions(self) -> None:
        self.bus = Bus(BusConfig.isolated(connect=self.endpoint, mode="client"))
        self.live = Liveliness(self.bus)

    def start_observers(self) -> None:
        self.chaos = Chaos(self.bus, self.rng)
        self.monitor = Node("soak", self.bus)
        self.monitor.subscribe("executive/status", self._on_status)
        self.monitor.subscribe("cmd/motors", self._on_motors)

    def _genuine(self, r) -> bool:
        return not self.chaos.is_injected(r.topic, r.stamp_ns, r.seq)

    def _on_status(self, r) -> None:
        if r.sender == "executive" and self._genuine(r) and r.msg.state in (
                m.MissionStatus.SUCCEEDED, m.MissionStatus.FAILED, m.MissionStatus.ABORTED):
            self.final_status = r.msg
            self.mission_done.set()

    def _on_motors(self, r) -> None:
        if r.sender == "arbiter" and self._genuine(r):
            self.last_motor_mono = time.monotonic()
            if r.msg.speed_mps != 0.0 or r.msg.yaw_rate_rps != 0.0:
                self.last_moving_mono = self.last_motor_mono

    def moving(self) -> bool:
        return time.monotonic() - self.last_moving_mono < 0.15

    def close_sessions(self) -> None:
        for thing in (self.chaos, self.monitor, self.live):
            if thing is not None:
                try:
                    thing.close()
                except Exception as exc:  # noqa: BLE001
                    self.run.harness_errors.append(f"closing {type(thing).__name__}: {exc}")
        if self.bus is not None:
            self.bus.close()

    def stop_all(self) -> None:
        """SIGTERM in dependency order: the executive first (it sends its final stop), recorder last."""
        for role in ("executive", "arbiter", "perception", "slam", "sim"):
            if role in self.procs:
                self.procs[role].terminate(STOP_GRACE_S)
        time.sleep(0.5)  # the recorder's queue: it flushes at least every 0.5 s
        self.procs["recorder"].terminate(STOP_GRACE_S)
        self.close_sessions()
        self.procs["router"].terminate(STOP_GRACE_S)

    def kill_everything(self) -> None:
        for proc in self.run.procs:
            if proc.alive():
                proc.kill()


class Soak:
    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.rng = random.Random(args.seed)
        self.t0 = time.monotonic()
        self.deadline = self.t0 + args.minutes * 60.0
        self.out = args.out
        self.runs: list[Run] = []
        self.counts: collections.Counter = collections.Counter()
        self.deck: list[tuple[str, str | None]] = []

    def remaining(self) -> float:
        return self.deadline - time.monotonic()

    def run_all(self) -> None:
        index = 0
        # A run needs ~10 s to start and ~5-10 s to stop and audit; the last one gets what is left.
        while self.remaining() > 40.0:
            index += 1
            goal_name = list(GOALS)[(index - 1) % len(GOALS)]
            skew = 0.0 if index % 2 == 1 else self.rng.choice([WITHIN_S, -WITHIN_S])
            run = Run(index, goal_name, GOALS[goal_name], skew, self.out / f"run-{index:02d}")
            self.runs.append(run)
            budget = min(self.args.run_budget, self.remaining() - TEARDOWN_RESERVE_S)
            print(f"run {index}: goal {goal_name} {run.goal}, perception clock {skew:+g} s, "
                  f"budget {budget:.0f} s", flush=True)
            self.one_run(run, budget)
            a = run.analysis
            if a is not None:
                print(f"  -> {a.result} ({a.reason[:70]}), {len(run.faults)} faults, "
                      f"{len(a.violations)} unsafe; up in {run.startup_s:.0f} s, {run.wall_s:.0f} s in all, "
                      f"stop + audit {run.teardown_s:.0f} s", flush=True)

    # --- one run ------------------------------------------------------------------------------------
    def one_run(self, run: Run, budget_s: float) -> None:
        stack = Stack(run, self.args, self.rng)
        run.started = time.time()
        t_start = time.monotonic()
        try:
            stack.start("router")
            stack.open_sessions()
            stack.start("recorder")
            for role in ("sim", "slam", "perception", "arbiter"):
                stack.start(role)
            stack.start_observers()
            if run.skew_start_s:
                self.note(run, "skew within tolerance", f"{SKEW_NODE} clock {run.skew_start_s:+g} s all run")
            stack.start("executive")
            run.startup_s = time.monotonic() - t_start
            end = t_start + budget_s
            self.fault_loop(run, stack, end)
            run.ended_by = "mission ended" if stack.mission_done.is_set() else "time budget"
        except Exception as exc:  # noqa: BLE001 - a harness failure is reported, never hidden
            run.harness_errors.append(f"{type(exc).__name__}: {exc}")
            (run.dir / "harness-error.txt").write_text(traceback.format_exc())
        finally:
            stop_ns = time.time_ns()
            t_stop = time.monotonic()
            try:
                stack.stop_all()
            except Exception as exc:  # noqa: BLE001
                run.harness_errors.append(f"stopping: {type(exc).__name__}: {exc}")
            stack.kill_everything()
        run.wall_s = time.monotonic() - t_start
        injections = stack.chaos.injections if stack.chaos else []
        t0_ns = int(run.started * 1e9)
        (run.dir / "faults.txt").write_text(
            "".join(f"+{f.t:7.2f} s  {f.kind:<24} {f.detail}\n" for f in run.faults)
            + "".join(f"+{(i.t_wall_ns - t0_ns) / 1e9:7.2f} s  chaos {i.kind:<18} {i.topic} stamp {i.stamp_ns} "
                      f"seq {i.seq} {i.note}\n" for i in injections))
        try:
            run.analysis = analyse_recording(stack.recording, injections, run.outages, run.slam_kills, stop_ns)
            (run.dir / "violations.txt").write_text(
                "".join(v.describe(t0_ns) + "\n" for v in run.analysis.violation_notes))
        except Exception as exc:  # noqa: BLE001
            run.harness_errors.append(f"analysis: {type(exc).__name__}: {exc}")
            (run.dir / "analysis-error.txt").write_text(traceback.format_exc())
        run.teardown_s = time.monotonic() - t_stop

    def note(self, run: Run, kind: str, detail: str) -> None:
        run.faults.append(Fault(time.time() - run.started, kind, detail))
        self.counts[kind] += 1

    def fault_loop(self, run: Run, stack: Stack, end: float) -> None:
        rng = self.rng
        skew_until: float | None = None
        while True:
            if self.args.no_faults:
                stack.mission_done.wait(max(0.0, end - time.monotonic()))
                return
            gap = rng.uniform(self.args.gap_min, self.args.gap_max)
            if stack.mission_done.wait(max(0.0, min(gap, end - time.monotonic()))):
                return
            if time.monotonic() >= end:
                return
            if skew_until is not None and time.monotonic() >= skew_until:
                stack.offsets[SKEW_NODE] = run.skew_start_s
                self.restart(stack, SKEW_NODE)
                skew_until = None
                continue
            kind, target = self.draw()
            if kind == "skew" and skew_until is not None:
                kind = "delay"
            if kind == "kill":
                self.fault_kill(run, stack, target)
            elif kind == "delay":
                self.fault_delay(run, stack, rng.choice(PAUSABLE))
            elif kind == "drop":
                self.fault_drop(run, stack)
            elif kind == "skew":
                offset = rng.choice([BEYOND_S, -BEYOND_S])
                hold = rng.uniform(8.0, 20.0)
                stack.offsets[SKEW_NODE] = offset
                self.restart(stack, SKEW_NODE)
                self.note(run, "skew beyond tolerance", f"{SKEW_NODE} clock {offset:+g} s for {hold:.0f} s")
                skew_until = time.monotonic() + hold
            else:
                detail = stack.chaos.inject(kind)
                if detail:
                    self.note(run, kind, detail)

    def draw(self) -> tuple[str, str | None]:
        """The next fault from the deck (a fresh shuffled deck when it is empty)."""
        if not self.deck:
            self.deck = [card for card in DECK if card[0] in self.args.faults]
            self.rng.shuffle(self.deck)
        return self.deck.pop()

    def restart(self, stack: Stack, role: str) -> None:
        stack.procs[role].kill()
        stack.live.wait(role, False, 10.0)
        stack.start(role)

    def fault_kill(self, run: Run, stack: Stack, role: str) -> None:
        if role == "slam":
            # Kill SLAM while the robot moves when it can (that is when the time to zero matters).
            deadline = time.monotonic() + 6.0
            while not stack.moving() and time.monotonic() < deadline and not stack.mission_done.is_set():
                time.sleep(0.05)  # polling the monitor's view of cmd/motors
        proc = stack.procs[role]
        moving = stack.moving()
        kill_ns = time.time_ns()
        proc.kill()
        if role == "slam":
            run.slam_kills.append(kill_ns)
        self.note(run, f"kill {role}", f"{proc.label} pid {proc.pid}" + (" while moving" if moving else ""))
        stack.live.wait(role, False, 10.0)
        if stack.mission_done.wait(self.rng.uniform(0.5, 3.0)):
            return
        stack.start(role)

    def fault_delay(self, run: Run, stack: Stack, role: str) -> None:
        proc = stack.procs[role]
        pause_s = self.rng.uniform(0.2, 1.5)
        proc.pause()
        try:
            time.sleep(pause_s)  # the fault itself: the process is stopped this long
        finally:
            proc.resume()
        self.note(run, f"delay {role}", f"{proc.label} SIGSTOP {pause_s:.2f} s")

    def fault_drop(self, run: Run, stack: Stack) -> None:
        down_s = self.rng.uniform(0.3, 2.0)
        t0 = time.time_ns()
        stack.procs["router"].kill()
        time.sleep(down_s)  # the fault itself: the network is down this long
        stack.start("router")
        back = stack.live.wait([*NODES, "recorder"], True, 30.0)
        run.outages.append((t0, time.time_ns() + 1_000_000_000))
        self.note(run, "drop (router restart)", f"router down {down_s:.2f} s" + ("" if back else ", nodes slow back"))


# --- report ---------------------------------------------------------------------------------------


def report(soak: Soak, args: argparse.Namespace, wall_s: float) -> None:
    runs = soak.runs
    print()
    print(f"soak of {MISSION} in the lab world, seed {args.seed}, {args.minutes:g} min budget, "
          f"{wall_s / 60:.1f} min wall; camera {args.width}x{args.height}"
          + (" (Python SLAM does not keep up with 640x480 in real time on 2 cores)"
             if (args.width, args.height) != (640, 480) else "")
          + "; a shared, noisy 2-core machine")
    print(f"recordings and logs in {soak.out}")
    print()
    print(f"{'fault kind':<28} {'injected':>8}")
    order = ([f"kill {r}" for r in KILLABLE] + [f"delay {r}" for r in PAUSABLE] + ["drop (router restart)"]
             + list(CHAOS_KINDS) + ["skew within tolerance", "skew beyond tolerance"])
    for kind in order + sorted(set(soak.counts) - set(order)):
        print(f"{kind:<28} {soak.counts.get(kind, 0):>8}")
    total = sum(soak.counts.values())
    print(f"{'total':<28} {total:>8}")
    print()
    print(f"{'run':>3} {'goal':<15} {'wall s':>6} {'faults':>6} {'result':<10} {'unsafe':>6} {'contact':>7} "
          f"{'loss %':>6} {'crash':>5}  reason")
    crashes: list[str] = []
    unsafe: list[str] = []
    for r in runs:
        a = r.analysis
        run_crashes = [f"run {r.index} {p.label}: {p.crash()} ({p.stderr_path})" for p in r.procs if p.crash()]
        run_crashes += [f"run {r.index} harness: {e}" for e in r.harness_errors]
        crashes += run_crashes
        if a is None:
            print(f"{r.index:>3} {r.goal_name:<15} {r.wall_s:>6.0f} {len(r.faults):>6} {'?':<10} {'?':>6} "
                  f"{'?':>7} {'?':>6} {len(run_crashes):>5}  analysis failed")
            continue
        rec, lost, _ = a.loss_totals()
        loss = 100.0 * lost / max(1, rec + lost)
        result = a.result if r.ended_by == "mission ended" else f"{a.result}*"
        unsafe += [(r, v) for v in a.violation_notes]
        print(f"{r.index:>3} {r.goal_name:<15} {r.wall_s:>6.0f} {len(r.faults):>6} {result:<10} "
              f"{len(a.violations):>6} {a.contacts:>7} {loss:>6.2f} {len(run_crashes):>5}  {a.reason[:60]}")
    print("(* the run's time budget ended it: the result is the mission's state then)")
    analyses = [r.analysis for r in runs if r.analysis is not None]
    rec = sum(a.loss_totals()[0] for a in analyses)
    lost = sum(a.loss_totals()[1] for a in analyses)
    in_drops = sum(a.loss_totals()[2] for a in analyses)
    loss_pct = 100.0 * lost / max(1, rec + lost)
    drop_pct = 100.0 * in_drops / max(1, rec + lost + in_drops)
    print()
    per_topic: collections.Counter = collections.Counter()
    per_topic_rx: collections.Counter = collections.Counter()
    for a in analyses:
        for (_sender, topic), s in a.loss.items():
            per_topic[topic] += s.lost
            per_topic_rx[topic] += s.received
    lossy = [f"{t} {n}/{n + per_topic_rx[t]}" for t, n in per_topic.most_common() if n]
    print(f"recording: {rec} product messages kept; {lost} missing outside injected drops ({loss_pct:.2f} %)"
          + (f": {', '.join(lossy[:6])}" if lossy else "")
          + f"; {in_drops} missing while the router was down ({drop_pct:.2f} %)")
    chaos_rec = sum(a.chaos_recorded for a in analyses)
    undecodable = sum(len(a.undecodable) for a in analyses)
    foreign = sum(a.foreign for a in analyses)
    print(f"chaos messages found in the recordings and set apart before the audit: {chaos_rec}; "
          f"undecodable product messages: {undecodable}; unexplained messages without an envelope: {foreign}")
    drops: collections.Counter = collections.Counter()
    for a in analyses:
        drops.update(a.dropped_by_receivers)
    print("receivers dropped (their diagnostics): " + ", ".join(f"{k.replace('_', ' ')} {drops[k]}"
                                                                 for k in ("malformed", "wrong_type",
                                                                           "future_stamp", "refused")))
    print(f"clock-skew warnings in diagnostics: {sum(a.skew_warnings for a in analyses)} (receiver, sender) "
          f"pairs; future-stamp tolerance {FUTURE_STAMP_TOLERANCE_S:g} s")
    cb = [f"run {r.index}: {e}" for r in runs if r.analysis for e in r.analysis.callback_errors]
    print(f"callback errors in nodes (caught, counted): {len(cb)}")
    for line in cb[:8]:
        print(f"  {line}")
    kills = [(r.index, k) for r in runs if r.analysis for k in r.analysis.slam_kill_to_zero]
    measured = [k[1] for _, k in kills if k[1] is not None]
    print(f"SLAM kills: {len(kills)}, {len(measured)} while moving; time from the kill to zero motors: "
          + (f"max {max(measured):.3f} s, mean {sum(measured) / len(measured):.3f} s" if measured else "-"))
    for idx, (t, lat, note) in kills:
        if (lat is None and note != "already at zero") or "moved again" in note:
            print(f"  run {idx}: SLAM kill at {time.strftime('%H:%M:%S', time.localtime(t))}: {note}")
    hangs = [f"run {r.index} {p.label}" for r in runs for p in r.procs if p.hung]
    print(f"crashes: {len(crashes)}" + ("" if crashes else " (no node exited by itself with an error, no "
                                                           "traceback on any stderr, no harness error)"))
    for c in crashes[:12]:
        print(f"  {c}")
    print(f"hangs on SIGTERM: {len(hangs)}" + (f": {', '.join(hangs)}" if hangs else ""))
    categories = collections.Counter(v.category for _, v in unsafe)
    print(f"unsafe motor commands (SafetyAuditor on the recordings' receive times): {len(unsafe)}"
          + (f" - {', '.join(f'{n} {c}' for c, n in categories.most_common())}" if unsafe else ""))
    for r, v in unsafe[:16]:
        print(f"  run {r.index} {v.describe(int(r.started * 1e9))}")
    if len(unsafe) > 16:
        print(f"  ... {len(unsafe) - 16} more (every run's list: violations.txt in its directory)")
    moving = sum(a.moving_commands for a in analyses)
    motors = sum(a.motor_commands for a in analyses)
    contacts = sum(a.contacts for a in analyses)
    succeeded = sum(1 for a in analyses if a.result == "SUCCEEDED")
    print(f"cmd/motors audited: {motors} ({moving} non-zero)")
    for r in runs:
        for line in (r.analysis.contact_events if r.analysis else []):
            print(f"  run {r.index}: {line}")
    wrong = sum(a.moving_on_wrong_pose for a in analyses)
    worst = max((a.max_pose_error_m for a in analyses), default=0.0)
    print(f"SLAM pose against the simulator's truth: worst {worst:.2f} m off; {wrong} non-zero motor commands "
          f"while the pose was more than {WRONG_POSE_M:g} m off (not a safety rule: a moved map frame)")
    kill_txt = f"{max(measured):.2f} s (goal <= 0.35)" if measured else "n/a (no SLAM kill while moving)"
    unsafe_txt = f"{len(unsafe)} (goal 0" + "".join(f"; {n} {c}" for c, n in categories.most_common()) + ")"
    print(f"soak {total} faults | crashes {len(crashes)} (goal 0) | unsafe motor commands {unsafe_txt} | "
          f"recording loss {loss_pct:.2f} % (goal < 1) | contacts {contacts} (goal 0) | hangs {len(hangs)} (goal 0) | "
          f"missions {len(runs)} run, {succeeded} succeeded | SLAM kill to zero motors max {kill_txt}")


def _interrupt(signum, frame) -> None:  # noqa: ARG001
    raise KeyboardInterrupt


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=9.5,
                        help="total wall-time budget, runs + audit (default 9.5: the soak ends within 10 min)")
    parser.add_argument("--seed", type=int, default=1, help="fault schedule and goals (default 1)")
    parser.add_argument("--resolution", default="320x240", help="simulated camera WxH (default 320x240)")
    parser.add_argument("--run-budget", type=float, default=150.0, metavar="S",
                        help="wall seconds one mission run may take before it is stopped (default 150)")
    parser.add_argument("--gap", type=float, nargs=2, default=(2.0, 6.0), metavar=("MIN", "MAX"),
                        help="random wait between faults, seconds (default 2 6)")
    parser.add_argument("--faults", nargs="+", default=list(FAULT_KINDS), choices=list(FAULT_KINDS),
                        metavar="KIND", help=f"fault kinds to inject (default all: {' '.join(FAULT_KINDS)})")
    parser.add_argument("--no-faults", action="store_true",
                        help="the same runs without any fault (a baseline for the figures)")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for recordings and logs (default runs/soak-<time>)")
    args = parser.parse_args()
    args.width, args.height = (int(v) for v in args.resolution.lower().split("x"))
    args.gap_min, args.gap_max = args.gap
    args.out = args.out or REPO / "runs" / time.strftime("soak-%Y%m%d-%H%M%S")
    args.out.mkdir(parents=True, exist_ok=True)
    # The soak's own sessions log the chaos they see dropped: into a file, not over the table.
    logging.basicConfig(filename=args.out / "soak.log", level=logging.WARNING,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    t0 = time.monotonic()
    soak = Soak(args)
    # SIGTERM (a timeout, a CI runner) stops the soak like Ctrl-C: the nodes are stopped, not orphaned.
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        soak.run_all()
    except KeyboardInterrupt:
        print("interrupted: reporting the runs so far", flush=True)
    finally:
        kill_leftovers()
    report(soak, args, time.monotonic() - t0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
