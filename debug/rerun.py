"""Re-execute the executive offline on a recording's inputs and compare its decisions tick for tick.

Every recorded `executive/tree` snapshot names the input messages its tick saw (topic, seq). The
rerun offers exactly those messages, in that order, to a fresh InputCollector, takes the snapshot at
the recorded tick time and ticks a fresh Executive. A tick is a pure function of (inputs, clock, tree
state), so an unchanged mission reproduces every snapshot; a changed mission or parameter shows the
first tick where the decisions part, side by side, and how the run would have ended on the same
inputs. The inputs stay the recorded ones: what the robot would then have seen is not known.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Sequence

from bus_schemas import sk8o_msgs_pb2 as m
from common.received import Received
from common.recording import RecordedMessage, RecordingError
from common.treewalk import walk_snapshot
from debug.scan import scan
from executive.inputs import EVENT_TOPICS, INPUT_TOPICS, InputCollector
from executive.mission import load_mission
from executive.runtime import Executive
from skills.planning import kernels

DEFAULT_CONTROL_PERIOD_S = 1.0 / 15.0


class RerunError(RecordingError):
    """A recording that cannot be re-run (no mission named, no tree snapshots)."""


@dataclass
class Difference:
    what: str  # "command", "root", "node 'name'", "blackboard key", "inputs"
    recorded: str
    rerun: str


@dataclass
class Divergence:
    tick: int
    t_s: float
    differences: list[Difference]
    recorded_tree: list[str]
    rerun_tree: list[str]


@dataclass
class RerunReport:
    recording: str
    mission_file: str
    overrides: list[str]
    ticks: int
    divergent_ticks: int
    first: Divergence | None
    recorded_result: str
    rerun_result: str
    rerun_reason: str
    recorded_span_s: float
    wall_s: float
    missing_inputs: int = 0
    # Node status changes that differ, in time order: "+" rerun only, "-" recorded only, "~" both at
    # different times.
    decision_changes: list[str] = field(default_factory=list)

    @property
    def identical(self) -> bool:
        return self.first is None and self.missing_inputs == 0

    @property
    def speed_x(self) -> float:
        return self.recorded_span_s / self.wall_s if self.wall_s > 0 else float("inf")

    def to_json(self) -> dict:
        out = asdict(self)
        out["identical"] = self.identical
        out["speed_x"] = round(self.speed_x, 1)
        return out


def _tree_lines(snap: m.TreeSnapshot) -> list[str]:
    lines = [f"{'  ' * depth}[{n.status}] {n.name}" + (f": {n.feedback}" if n.feedback else "")
             for n, depth in walk_snapshot(snap)]
    c = snap.command
    lines.append(f"command {c.speed_mps:.4f} m/s {c.yaw_rate_rps:.4f} rad/s ({c.source})")
    return lines


class _Transitions:
    """Node status changes of one side of the comparison, as (t_s, "name: A -> B")."""

    def __init__(self) -> None:
        self.status: dict[int, str] = {}
        self.events: list[tuple[float, str]] = []

    def copy(self) -> "_Transitions":
        out = _Transitions()
        out.status, out.events = dict(self.status), list(self.events)
        return out

    def add(self, t_s: float, snap: m.TreeSnapshot) -> None:
        for n in snap.nodes:
            before = self.status.get(n.id)
            if before != n.status:
                self.status[n.id] = n.status
                if before is not None or n.status != "INVALID":
                    self.events.append((t_s, f"{n.name}: {before or 'INVALID'} -> {n.status}"))


def decision_changes(recorded: list[tuple[float, str]], rerun: list[tuple[float, str]],
                     limit: int = 20) -> list[str]:
    """The status changes that differ between the two runs, aligned like a diff, in time order."""
    import difflib

    out: list[tuple[float, str]] = []
    matcher = difflib.SequenceMatcher(a=[e for _, e in recorded], b=[e for _, e in rerun], autojunk=False)
    for tag, i1, i2, j1, j2 in matcher.get_opcodes():
        if tag == "equal":
            out += [(tb, f"~ {tb:8.3f} s  {e}  (recorded at {ta:.3f} s)")
                    for (ta, e), (tb, _) in zip(recorded[i1:i2], rerun[j1:j2], strict=True) if abs(ta - tb) > 1e-6]
            continue
        out += [(t, f"- {t:8.3f} s  {e}  (recorded only)") for t, e in recorded[i1:i2]]
        out += [(t, f"+ {t:8.3f} s  {e}  (rerun only)") for t, e in rerun[j1:j2]]
    out.sort(key=lambda item: item[0])
    lines = [text for _, text in out[:limit]]
    if len(out) > limit:
        lines.append(f"... and {len(out) - limit} more")
    return lines


def compare_snapshots(recorded: m.TreeSnapshot, rerun: m.TreeSnapshot) -> list[Difference]:
    """What differs between two snapshots of the same tick (timestamps and mission names aside)."""
    diffs: list[Difference] = []
    rc, nc = recorded.command, rerun.command
    if (rc.speed_mps, rc.yaw_rate_rps, rc.source) != (nc.speed_mps, nc.yaw_rate_rps, nc.source):
        diffs.append(Difference("command", f"{rc.speed_mps:.4f} m/s {rc.yaw_rate_rps:.4f} rad/s ({rc.source})",
                                f"{nc.speed_mps:.4f} m/s {nc.yaw_rate_rps:.4f} rad/s ({nc.source})"))
    if recorded.root_status != rerun.root_status:
        diffs.append(Difference("root", recorded.root_status, rerun.root_status))
    rn = {n.id: n for n in recorded.nodes}
    nn = {n.id: n for n in rerun.nodes}
    for node_id in sorted(set(rn) | set(nn)):
        a, b = rn.get(node_id), nn.get(node_id)
        if a is None or b is None:
            diffs.append(Difference(f"node {node_id}", a.name if a else "(absent)", b.name if b else "(absent)"))
        elif (a.name, a.status, a.feedback) != (b.name, b.status, b.feedback):
            diffs.append(Difference(f"node '{a.name}'", f"{a.status}: {a.feedback}", f"{b.status}: {b.feedback}"))
    rb = {kv.key: kv.value for kv in recorded.blackboard_changes}
    nb = {kv.key: kv.value for kv in rerun.blackboard_changes}
    for key in sorted(set(rb) | set(nb)):
        if rb.get(key) != nb.get(key):
            diffs.append(Difference(f"blackboard {key}", rb.get(key, "(unchanged)"), nb.get(key, "(unchanged)")))
    ri = [(i.topic, i.seq) for i in recorded.inputs]
    ni = [(i.topic, i.seq) for i in rerun.inputs]
    if ri != ni:
        diffs.append(Difference("inputs", str(ri), str(ni)))
    return diffs


def _mission_source(meta: dict[str, str], mission: str | None, overrides: Sequence[str]) -> tuple[str, list[str]]:
    """The mission file and --set values: the recorded run's, then the user's (which win)."""
    recorded = mission or meta.get("mission")
    if not recorded:
        raise RerunError("the recording does not name its mission file (metadata 'sk8o'/'mission'); "
                         "give one with --mission, and the run's --set values with --set")
    return recorded, [*recorded_overrides(meta.get("overrides", "")), *overrides]


def recorded_overrides(text: str) -> list[str]:
    """The --set values a recording's metadata names: a JSON list, or the texts joined by spaces.

    Joined texts are split at spaces and re-joined where a piece holds no '=' (a YAML value with
    spaces, such as goal={x: 1.0, y: 5.5}).
    """
    text = text.strip()
    if not text:
        return []
    try:
        value = json.loads(text)
    except ValueError:
        value = None
    if isinstance(value, list):
        return [str(v) for v in value]
    sets: list[str] = []
    for piece in text.split(" "):
        if "=" in piece or not sets:
            sets.append(piece)
        else:
            sets[-1] += " " + piece
    return sets


def rerun_recording(path: str | Path, mission: str | None = None, overrides: Sequence[str] = (),
                    control_period_s: float | None = None) -> RerunReport:
    """Tick a fresh executive on the recorded inputs and compare every snapshot with the recorded one."""
    started = time.perf_counter()
    rec = scan(path, ("executive/tree", "executive/status", *INPUT_TOPICS))
    meta = rec.sk8o_metadata
    mission_file, sets = _mission_source(meta, mission, overrides)
    if not Path(mission_file).exists():
        raise RerunError(f"mission file {mission_file} named by the recording does not exist here; "
                         "give the mission with --mission")
    period_s = control_period_s or float(meta.get("control_period_s", DEFAULT_CONTROL_PERIOD_S))
    # The grid searches the recorded run used (A* may break equal-cost ties differently between the
    # two); recordings from before the compiled searches used scipy's.
    with kernels.searches(meta.get("planner_searches", "scipy")):
        return _rerun(path, rec, meta, mission_file, sets, period_s, started)


def _rerun(path: str | Path, rec, meta: dict[str, str], mission_file: str, sets: list[str], period_s: float,
           started: float) -> RerunReport:
    executive = Executive(load_mission(mission_file, sets), period_s)
    collector = InputCollector()
    # Recorded inputs by (topic, seq, stamp): several senders of one topic (operator tools) each
    # number their messages from 1, so the sequence number alone is ambiguous.
    inputs: dict[tuple[str, int, int], RecordedMessage] = {}
    decoded: dict[tuple[str, int, int], Received] = {}
    trees: list[RecordedMessage] = []
    recorded_result = "UNKNOWN"
    for r in rec.messages:
        if r.topic == "executive/tree":
            trees.append(r)
        elif r.topic == "executive/status":
            recorded_result = m.MissionStatus.State.Name(r.decode().state)
        else:
            inputs[(r.topic, r.seq, r.publish_time_ns)] = r
    if not trees:
        raise RerunError(f"{rec.path}: no executive/tree snapshots to re-run")
    first: Divergence | None = None
    divergent = 0
    missing = 0
    # Status changes are collected from the first divergent tick on: until then the rerun made the
    # recorded decisions, so both sides' changes are the recorded ones (read from the earlier trees).
    recorded_changes, rerun_changes = _Transitions(), None
    # What the collector already holds per latest-value topic: offering the same message again changes
    # nothing, and most inputs (grid, tracking, floor) stay the same for many ticks.
    held: dict[str, tuple[str, int, int]] = {}
    for i, r in enumerate(trees):
        recorded = r.decode()
        t_s = rec.rel_s(r.log_time_ns)
        for ref in recorded.inputs:
            key = (ref.topic, ref.seq & 0xFFFFFFFF, ref.stamp_ns)
            if held.get(ref.topic) == key:
                continue
            received = decoded.get(key)
            if received is None:
                found = inputs.get(key)
                if found is None:
                    missing += 1
                    continue
                # Handed over as the executive got it: same stamp, same receipt time (pose freshness).
                received = Received(found.topic, found.decode(), found.publish_time_ns, ref.seq,
                                    ref.sender or "recording", ref.received_ns or found.publish_time_ns)
                decoded[key] = received
            collector.offer(received)
            if ref.topic not in EVENT_TOPICS:
                held[ref.topic] = key
        result = executive.tick(collector.take(recorded.timestamp.ToNanoseconds()))
        produced = result.snapshot
        if produced.mission != recorded.mission:
            produced.mission = recorded.mission
        diffs = [] if produced.SerializeToString() == r.data else compare_snapshots(recorded, produced)
        if rerun_changes is None and diffs:
            for earlier in trees[:i]:
                recorded_changes.add(rec.rel_s(earlier.log_time_ns), earlier.decode())
            rerun_changes = recorded_changes.copy()
        if rerun_changes is not None:
            recorded_changes.add(t_s, recorded)
            rerun_changes.add(t_s, produced)
        if not diffs:
            continue
        divergent += 1
        if first is None:
            first = Divergence(recorded.tick, t_s, diffs, _tree_lines(recorded), _tree_lines(produced))
    span_s = (trees[-1].log_time_ns - trees[0].log_time_ns) / 1e9 + period_s
    return RerunReport(str(rec.path), mission_file, sets, len(trees), divergent, first, recorded_result,
                       m.MissionStatus.State.Name(executive.state), executive.reason, span_s,
                       time.perf_counter() - started, missing,
                       decision_changes(recorded_changes.events, rerun_changes.events)
                       if rerun_changes is not None else [])


def format_report(report: RerunReport) -> str:
    lines = [f"rerun of {report.recording}",
             f"mission {report.mission_file}" + (f" with {' '.join(report.overrides)}" if report.overrides else ""),
             f"{report.ticks} ticks re-executed in {report.wall_s:.2f} s ({report.speed_x:.0f}x real time)"]
    if report.missing_inputs:
        lines.append(f"warning: {report.missing_inputs} input references not found in the recording "
                     "(recorded without those topics, or cut off)")
    if report.first is None:
        lines.append(f"identical: every one of the {report.ticks} ticks made the recorded decisions "
                     f"(result {report.recorded_result})")
        return "\n".join(lines)
    d = report.first
    lines += [f"DIVERGED at tick {d.tick} (t = {d.t_s:.3f} s); {report.divergent_ticks} of {report.ticks} ticks differ",
              "", "what differs (recorded | rerun):"]
    for diff in d.differences:
        lines.append(f"  {diff.what}:\n      recorded: {diff.recorded}\n      rerun:    {diff.rerun}")
    width = max(len(s) for s in d.recorded_tree + ["recorded"]) + 2
    lines += ["", f"{'recorded':<{width}}| rerun"]
    for i in range(max(len(d.recorded_tree), len(d.rerun_tree))):
        a = d.recorded_tree[i] if i < len(d.recorded_tree) else ""
        b = d.rerun_tree[i] if i < len(d.rerun_tree) else ""
        mark = "  " if a == b else "!="
        lines.append(f"{a:<{width}}|{mark} {b}")
    if report.decision_changes:
        lines += ["", "decisions that differ on the same inputs (node status changes):"]
        lines += [f"  {line}" for line in report.decision_changes]
    lines += ["", f"recorded result: {report.recorded_result}",
              f"rerun result on the same inputs: {report.rerun_result} ({report.rerun_reason})"]
    return "\n".join(lines)
