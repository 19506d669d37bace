"""What a recording says about a run: topics, mission result, the decision timeline, the tree at T.

The timeline puts every decision on one line with its time (seconds since the recording's first
message): node status changes with the node's own feedback, mission state changes, tracking state
changes, replans with their trigger, mapping pauses and resumes, watchdog and e-stop events, and (in
simulated runs) every contact of the robot with an obstacle, from `sim/truth`. `tree_at`
shows the whole tree at one instant with the blackboard and the inputs that tick saw, which answers
"why did the robot do that at t = 12.3 s?"; `write_tree_png` draws that tree as a picture.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import RecordedMessage, RecordingError
from common.treewalk import walk_tree
from debug.diagnostics import summary as diagnostics_summary
from debug.diagnostics import table as diagnostics_table
from debug.scan import ScannedRecording, scan
from debug.tree_picture import layout_tree, write_png

# Topics decoded for the timeline; everything else (camera frames, grids, poses) is only counted.
TIMELINE_TOPICS = ("executive/tree", "executive/status", "slam/tracking", "plan/path", "perception/control",
                   "cmd/motors", "cmd/estop", "cmd/estop/clear", "sim/truth", "diagnostics", "executive/command",
                   "log")
# Inputs a tick refers to, looked up when the tree at an instant is shown.
INPUT_TOPICS = ("slam/pose", "slam/tracking", "map/grid", "perception/floor", "perception/status",
                "robot/state", "executive/command")


class NoTreeError(RecordingError):
    """The recording holds no executive/tree snapshot at or before the asked instant."""


@dataclass
class Event:
    t_s: float
    kind: str  # node, mission, tracking, replan, mapping, watchdog, estop, contact, diagnostics, operator, scenario
    text: str
    tick: int = 0


@dataclass
class Inspection:
    path: str
    duration_s: float
    topics: list[dict]
    mission: str
    mission_file: str
    result: str
    reason: str
    ticks: int
    events: list[Event] = field(default_factory=list)
    simulated: bool = False  # the recording has sim/truth, so contacts are known
    contacts: int = 0  # contact onsets with obstacles
    first_contact: str = ""  # the first one, described
    diagnostics: list[dict] = field(default_factory=list)  # each node's last report (debug.diagnostics)
    malformed: int = 0  # decoded topics' messages whose bytes do not parse: skipped

    def to_json(self) -> dict:
        return asdict(self)


def _state_name(enum, value: int) -> str:
    try:
        return enum.Name(value)
    except ValueError:
        return str(value)


def inspect_recording(path: str | Path, scanned: ScannedRecording | None = None) -> Inspection:
    """Summary and decision timeline of a recording (finished or recovered)."""
    rec = scanned or scan(path, TIMELINE_TOPICS)
    events: list[Event] = []
    node_status: dict[int, str] = {}
    mission = result = reason = ""
    last_state: int | None = None
    last_tracking: int | None = None
    last_mode: int | None = None
    in_contact = False
    contacts = 0
    first_contact = ""
    simulated = False
    ticks = 0
    reports: dict[str, m.NodeDiagnostics] = {}
    last_verdict = ""
    malformed = 0
    for r in rec.messages:
        t_s = rec.rel_s(r.log_time_ns)
        msg = r.try_decode()
        if msg is None:  # garbled or forged bytes on a topic: skipped and counted, the rest still counts
            malformed += 1
            continue
        if r.topic == "executive/tree":
            snap = msg
            ticks += 1
            mission = mission or snap.mission
            for n in snap.nodes:
                before = node_status.get(n.id)
                if before != n.status:
                    node_status[n.id] = n.status
                    if before is None and n.status == "INVALID":
                        continue
                    text = f"{n.name}: {before or 'INVALID'} -> {n.status}"
                    events.append(Event(t_s, "node", text + (f" ({n.feedback})" if n.feedback else ""),
                                        snap.tick))
        elif r.topic == "executive/status":
            st = msg
            mission = st.mission or mission
            result, reason = _state_name(m.MissionStatus.State, st.state), st.reason
            if st.state != last_state:
                events.append(Event(t_s, "mission", f"mission {result.lower()}: {st.reason}", st.tick))
                last_state = st.state
            if st.command_id and st.command_id != last_verdict:
                last_verdict = st.command_id
                verdict = "applied" if st.command_accepted else "not applied"
                events.append(Event(t_s, "operator", f"command {verdict}: {st.command_reply}", st.tick))
        elif r.topic == "slam/tracking":
            tr = msg
            if tr.state != last_tracking:
                name = _state_name(m.TrackingStatus.State, tr.state).lower()
                events.append(Event(t_s, "tracking", f"tracking {name}" + (f": {tr.reason}" if tr.reason else "")
                                    + f" ({tr.inliers} inliers)"))
                last_tracking = tr.state
        elif r.topic == "plan/path":
            p = msg
            what = f"{p.length_m:.2f} m via {p.search_pass or '?'} ({p.planner})" if p.ok else f"failed: {p.reason}"
            events.append(Event(t_s, "replan", f"plan {p.plan_id} [{p.trigger or 'unknown'}]: {what}"))
        elif r.topic == "perception/control":
            c = msg
            action = _state_name(m.PerceptionControl.Action, c.action)
            label = {"PAUSE_MAPPING": "mapping paused", "RESUME_MAPPING": "mapping resumed",
                     "INIT_FLOOR": "floor fit requested", "RESET_MAP": "map reset"}.get(action, action)
            events.append(Event(t_s, "mapping", f"{label}: {c.reason}" if c.reason else label))
        elif r.topic == "cmd/motors":
            mc = msg
            if mc.mode != last_mode:
                if mc.mode in (m.MotorCommand.WATCHDOG, m.MotorCommand.ESTOP) or last_mode in (
                        m.MotorCommand.WATCHDOG, m.MotorCommand.ESTOP):
                    mode = _state_name(m.MotorCommand.Mode, mc.mode)
                    kind = "estop" if m.MotorCommand.ESTOP in (mc.mode, last_mode) else "watchdog"
                    events.append(Event(t_s, kind, f"motors {mode.lower()}" + (f": {mc.reason}" if mc.reason else "")))
                last_mode = mc.mode
        elif r.topic in ("cmd/estop", "cmd/estop/clear"):
            e = msg
            what = "e-stop engaged" if e.engaged else (
                "e-stop cleared" if r.topic == "cmd/estop/clear" else "e-stop release on cmd/estop (ignored)")
            events.append(Event(t_s, "estop", what + (f" by {e.source}" if e.source else "")
                                + (f": {e.reason}" if e.reason else "")))
        elif r.topic == "executive/command":
            c = msg
            action = _state_name(m.OperatorCommand.Action, c.action).lower()
            goal = f" ({c.goal.x:g}, {c.goal.y:g})" if c.action == m.OperatorCommand.SET_GOAL else ""
            events.append(Event(t_s, "operator", f"{action}{goal} from {c.sender or 'operator'}"
                                + (f": {c.reason}" if c.reason else "")))
        elif r.topic == "log":
            if msg.name == "scenario":  # what a scenario event did (scenarios/events.py), among the decisions
                events.append(Event(t_s, "scenario", msg.message.removeprefix("scenario: ")))
        elif r.topic == "diagnostics":
            d = msg
            reports[d.node] = d
            for w in d.warnings:
                events.append(Event(t_s, "diagnostics", f"{d.node}: {w}"))
        elif r.topic == "sim/truth":
            truth = msg
            simulated = True
            if truth.in_collision and not in_contact:
                contacts += 1
                text = contact_text(truth)
                first_contact = first_contact or f"at {t_s:.2f} s, {text}"
                events.append(Event(t_s, "contact", text))
            elif in_contact and not truth.in_collision:
                events.append(Event(t_s, "contact", f"contact ended: clearance {truth.min_clearance_m:.2f} m"))
            in_contact = truth.in_collision
    topics = [{"topic": c.topic, "type": c.schema_name, "count": c.count, "rate_hz": round(c.rate_hz, 2),
               "megabytes": round(c.bytes / 1e6, 3)} for c in sorted(rec.topics.values(), key=lambda c: c.topic)]
    meta = rec.sk8o_metadata
    return Inspection(str(rec.path), rec.duration_s, topics, mission, meta.get("mission", ""),
                      result or "UNKNOWN", reason, ticks, events, simulated, contacts, first_contact,
                      [diagnostics_summary(d) for _, d in sorted(reports.items())], malformed)


def contact_text(truth: m.SimTruth) -> str:
    """One contact onset: what was touched and where the robot stood (map frame)."""
    what = truth.contact_obstacle or "an obstacle"
    return (f"contact with {what}, robot at x {truth.robot_map.x_m:.2f}, y {truth.robot_map.y_m:.2f} m "
            f"(map frame; sim clock {truth.timestamp.ToNanoseconds() / 1e9:.2f} s)")


@dataclass
class TreeAt:
    """The tree as one tick left it, and what that tick knew."""

    t_s: float
    tick: int
    mission: str
    root_status: str
    command: dict
    nodes: list[dict]
    blackboard: dict[str, object]
    changed_this_tick: list[str]
    inputs: list[dict]

    def to_json(self) -> dict:
        return asdict(self)


def tree_at(path: str | Path, t_s: float, scanned: ScannedRecording | None = None) -> TreeAt:
    """The last tree snapshot at or before ``t_s`` seconds, with blackboard values and its inputs."""
    # Ticks log before their outputs and after their inputs: a second past T holds everything needed.
    rec = scanned or scan(path, ("executive/tree",) + INPUT_TOPICS, until_s=t_s + 1.0)
    blackboard: dict[str, object] = {}
    chosen: RecordedMessage | None = None
    chosen_snap = None
    for r in rec.messages:
        if r.topic != "executive/tree":
            continue
        if rec.rel_s(r.log_time_ns) > t_s + 1e-9:
            break
        snap = r.decode()
        for kv in snap.blackboard_changes:
            blackboard[kv.key] = _json_or_text(kv.value)
        chosen, chosen_snap = r, snap
    if chosen is None or chosen_snap is None:
        first_s = _first_tree_s(rec)
        where = "the recording has none" if math.isnan(first_s) else f"the first is at {first_s:.2f} s"
        raise NoTreeError(f"{rec.path}: no executive/tree snapshot at or before t = {t_s:.2f} s ({where})")
    inputs_by_ref = {(r.topic, r.seq): r for r in rec.messages if r.topic in INPUT_TOPICS}
    tick_ns = chosen_snap.timestamp.ToNanoseconds()
    inputs = []
    for ref in chosen_snap.inputs:
        found = inputs_by_ref.get((ref.topic, ref.seq & 0xFFFFFFFF))
        inputs.append({"topic": ref.topic, "seq": ref.seq, "age_s": round((tick_ns - ref.stamp_ns) / 1e9, 3),
                       "value": _describe_input(found) if found is not None else "(not in the recording)"})
    nodes = [{"id": n.id, "parent_id": n.parent_id, "name": n.name, "kind": n.kind, "status": n.status,
              "feedback": n.feedback} for n in chosen_snap.nodes]
    c = chosen_snap.command
    return TreeAt(rec.rel_s(chosen.log_time_ns), chosen_snap.tick, chosen_snap.mission, chosen_snap.root_status,
                  {"speed_mps": c.speed_mps, "yaw_rate_rps": c.yaw_rate_rps, "source": c.source}, nodes,
                  blackboard, [kv.key for kv in chosen_snap.blackboard_changes], inputs)


def write_tree_png(tree: TreeAt, path: str | Path) -> Path:
    """The tree at an instant drawn as the tree page draws it (debug.tree_picture), to a PNG file."""
    snap = m.TreeSnapshot(tick=tree.tick, mission=tree.mission, root_status=tree.root_status,
                          nodes=[m.TreeNode(**n) for n in tree.nodes])
    return write_png(layout_tree(snap), path, tree.t_s)


def _first_tree_s(rec: ScannedRecording) -> float:
    trees = [r for r in rec.messages if r.topic == "executive/tree"]
    return rec.rel_s(trees[0].log_time_ns) if trees else math.nan


def _json_or_text(value: str) -> object:
    try:
        return json.loads(value)
    except ValueError:
        return value


def _describe_input(r: RecordedMessage) -> str:
    msg = r.decode()
    if r.topic == "slam/pose":
        return (f"x {msg.robot.x_m:.2f} m, y {msg.robot.y_m:.2f} m, yaw {math.degrees(msg.robot.yaw_rad):.1f} deg; "
                f"rates yaw {math.degrees(msg.yaw_rate_rps):.0f} pitch {math.degrees(msg.pitch_rate_rps):.0f} deg/s")
    if r.topic == "slam/tracking":
        state = _state_name(m.TrackingStatus.State, msg.state).lower()
        return f"{state}" + (f" ({msg.reason})" if msg.reason else "") + f", {msg.inliers} inliers"
    if r.topic == "map/grid":
        rows = len(msg.data) // msg.row_stride if msg.row_stride else 0
        return f"{msg.column_count}x{rows} cells of {msg.cell_size.x:.2f} m"
    if r.topic == "perception/floor":
        return (f"valid, camera {msg.camera_height_m:.3f} m above the floor" if msg.valid
                else f"invalid: {msg.reason}")
    if r.topic == "perception/status":
        return "mapping " + ("on" if msg.mapping_enabled else f"paused ({msg.pause_reason})")
    if r.topic == "robot/state":
        mode = "balancing" if msg.balancing else (msg.balance_mode or "not balancing")
        odometry = (f"wheels {msg.measured_speed_mps:.3f} m/s, {math.degrees(msg.measured_yaw_rate_rps):.1f} deg/s"
                    if msg.odometry_valid else "no odometry")
        return f"battery {msg.battery_v:.1f} V, {mode}, {odometry}"
    if r.topic == "executive/command":
        return _state_name(m.OperatorCommand.Action, msg.action).lower() + (f" by {msg.sender}" if msg.sender else "")
    return type(msg).__name__


# --- text ---------------------------------------------------------------------------------------------
def format_inspection(ins: Inspection) -> str:
    lines = [f"recording  {ins.path}",
             f"duration   {ins.duration_s:.2f} s, {ins.ticks} ticks",
             f"mission    {ins.mission or '?'}" + (f" ({ins.mission_file})" if ins.mission_file else ""),
             f"result     {ins.result}" + (f": {ins.reason}" if ins.reason else "")]
    if ins.malformed:
        plural = "s" if ins.malformed != 1 else ""
        lines.append(f"malformed  {ins.malformed} message{plural} that do not parse, skipped")
    if ins.simulated:
        plural = "s" if ins.contacts > 1 else ""
        lines.append("contact    " + (f"{ins.contacts} onset{plural}, first: {ins.first_contact}" if ins.contacts
                                      else "none"))
    lines += ["", f"{'topic':<22} {'type':<26} {'count':>7} {'rate Hz':>8} {'MB':>8}"]
    for t in ins.topics:
        lines.append(f"{t['topic']:<22} {t['type']:<26} {t['count']:>7} {t['rate_hz']:>8.2f} {t['megabytes']:>8.2f}")
    if ins.diagnostics:
        lines += ["", *diagnostics_table(ins.diagnostics, "node (last report)")]
    lines += ["", f"decision timeline ({len(ins.events)} events)"]
    for e in ins.events:
        tick = f"#{e.tick}" if e.tick else ""
        lines.append(f"{e.t_s:9.3f} s {tick:>6}  {e.kind:<8} {e.text}")
    return "\n".join(lines)


def format_tree(tree: TreeAt) -> str:
    c = tree.command
    lines = [f"tree at t = {tree.t_s:.3f} s: tick {tree.tick} of {tree.mission}, root {tree.root_status}",
             f"command  {c['speed_mps']:.3f} m/s, {math.degrees(c['yaw_rate_rps']):.1f} deg/s from {c['source']}",
             ""]
    for n, depth in walk_tree(tree.nodes, lambda n: n["id"], lambda n: n["parent_id"]):
        feedback = f"  - {n['feedback']}" if n["feedback"] else ""
        lines.append(f"  {'  ' * depth}[{n['status']:<7}] {n['name']} ({n['kind']}){feedback}")
    lines += ["", "blackboard (* = changed this tick)"]
    for k, v in sorted(tree.blackboard.items()):
        text = json.dumps(v)
        if len(text) > 100:
            text = text[:97] + "..."
        lines.append(f"  {'*' if k in tree.changed_this_tick else ' '} {k} = {text}")
    lines += ["", "inputs this tick saw"]
    for i in tree.inputs:
        lines.append(f"  {i['topic']:<18} seq {i['seq']:<6} age {i['age_s']:6.3f} s  {i['value']}")
    return "\n".join(lines)
