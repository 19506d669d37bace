"""The executive core: one tick of a mission tree from an input snapshot.

`Executive.tick(snapshot)` handles operator commands, ticks the py_trees tree, catches any exception
from a skill (zero command, mission FAILED, the executive keeps running) and returns what to publish.
It reads no wall clock and no bus, so the same snapshots give the same results tick for tick.

Every operator command gets a verdict (`CommandReply`): applied or not, and a short sentence why. The
newest one rides on every MissionStatus (command_id, command_accepted, command_reply), so the sender
(`sk8o mission`) can tell "paused" from "ignored: the mission already succeeded".
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import py_trees
from py_trees.common import Status

from bus_schemas import sk8o_msgs_pb2 as m
from executive.builder import build_tree
from executive.inputs import InputSnapshot
from executive.mission.model import Mission
from skills.context import ExecutiveContext, TickOutputs
from skills.goal_range import goal_problem
from skills.inputs import input_ref

S = m.MissionStatus
C = m.OperatorCommand
_TERMINAL = (S.SUCCEEDED, S.FAILED, S.ABORTED)
_ACTION_WORDS = {C.START: "start", C.PAUSE: "pause", C.RESUME: "resume", C.ABORT: "abort", C.SET_GOAL: "goal"}
_STATE_WORDS = {S.IDLE: "waiting for start", S.RUNNING: "running", S.PAUSED: "paused"}


@dataclass(frozen=True)
class CommandReply:
    """The executive's verdict on one operator command: its sender's request id, applied or not, why."""

    request_id: str
    accepted: bool
    text: str

    def fill(self, status: m.MissionStatus) -> m.MissionStatus:
        """Put this verdict on ``status`` (returned for chaining)."""
        status.command_id, status.command_accepted, status.command_reply = self.request_id, self.accepted, self.text
        return status


class StatusFacts(NamedTuple):
    """What a MissionStatus says, taken when it is due; the message is made from them when asked for."""

    mission: str
    state: "m.MissionStatus.State"
    reason: str
    tick: int
    replans: int
    now_ns: int
    active_skill: str
    reply: CommandReply | None  # the verdict on the newest operator command
    goal: tuple[float, float] | None
    pose: tuple[float, float, float] | None

    def message(self) -> m.MissionStatus:
        st = m.MissionStatus(mission=self.mission, state=self.state, reason=self.reason, tick=self.tick,
                             replans=self.replans)
        st.timestamp.FromNanoseconds(self.now_ns)
        st.active_skill = self.active_skill
        if self.reply is not None:
            self.reply.fill(st)
        goal, pose = self.goal, self.pose
        if goal is not None:
            st.goal.x, st.goal.y = goal
            if pose is not None:
                st.distance_to_goal_m = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
        return st


@dataclass
class TickResult:
    tick: int
    command: m.VelocityCommand
    snapshot: m.TreeSnapshot
    status_facts: StatusFacts
    status_changed: bool
    outputs: TickOutputs = field(default_factory=TickOutputs)
    # This tick's verdicts in arrival order; ``status`` carries the last. A publisher sends one status
    # per earlier verdict too, so two commands in one tick both get an answer.
    replies: tuple[CommandReply, ...] = ()

    @functools.cached_property
    def status(self) -> m.MissionStatus:
        """The tick's MissionStatus, made on first use: a publisher sends it, a rerun never reads it."""
        return self.status_facts.message()


class Executive:
    def __init__(self, mission: Mission, control_period_s: float = 1.0 / 15.0, autostart: bool = True) -> None:
        self.mission = mission
        self.ctx = ExecutiveContext(mission.name, control_period_s)
        self.root = build_tree(mission.tree, self.ctx)
        self.nodes = list(self.root.iterate())
        self._ids = {id(b): i + 1 for i, b in enumerate(self.nodes)}
        self._parents = {id(b): (self._ids[id(b.parent)] if b.parent is not None and id(b.parent) in self._ids
                                 else 0) for b in self.nodes}
        self._leaves = [b for b in self.nodes if not b.children]  # the tree's shape is fixed once built
        # The nodes' fixed fields (id, parent, name, kind), set once instead of one message built per
        # node per tick.
        self._nodes_template = m.TreeSnapshot()
        for b in self.nodes:
            self._nodes_template.nodes.add(id=self._ids[id(b)], parent_id=self._parents[id(b)], name=b.name,
                                           kind=getattr(b, "sk8o_kind", type(b).__name__))
        # The nodes and input references as the last snapshot showed them: a tick rewrites only the nodes
        # whose status, feedback or name changed and the references to new messages, then every snapshot
        # starts as one C-level copy of them.
        self._nodes_state = m.TreeSnapshot()
        self._nodes_state.CopyFrom(self._nodes_template)
        self._node_shown: list[tuple[str, str, str]] = [("", "", b.name) for b in self.nodes]  # the template's
        self._node_msgs = list(self._nodes_state.nodes)
        self.tick_count = 0
        self.state = S.RUNNING if autostart else S.IDLE
        self.reason = "started" if autostart else "waiting for start"
        self._last_status_key: tuple | None = None
        self._map_id: str | None = None  # the map frame of the mission's first pose
        self.last_reply: CommandReply | None = None  # the verdict on the newest operator command
        self._replies = 0  # verdicts so far: each one is a status change, even when the state stays
        self._inputs_shown: list[tuple[str, int, int, int, str]] = []  # what each kept input reference says

    # --- operator ---------------------------------------------------------------------------------
    def _apply_command(self, cmd: m.OperatorCommand) -> CommandReply:
        """Apply one operator command if the mission's state allows it; the verdict either way."""
        accepted, text = self._verdict(cmd)
        reply = CommandReply(cmd.request_id, accepted, text)
        self.last_reply = reply
        self._replies += 1
        return reply

    def _verdict(self, cmd: m.OperatorCommand) -> tuple[bool, str]:
        a = cmd.action
        who = cmd.sender or "operator"
        why = f": {cmd.reason}" if cmd.reason else ""
        word = _ACTION_WORDS.get(a)
        if word is None:
            return False, f"unknown command action {a}: ignored"
        if self.state in _TERMINAL:
            return False, f"mission already {S.State.Name(self.state).lower()}: {word} ignored"
        now = _STATE_WORDS.get(self.state, S.State.Name(self.state).lower())
        if a == C.START:
            if self.state != S.IDLE:
                return False, f"start ignored: mission is {now}, not waiting for start"
            self.state, self.reason = S.RUNNING, f"started by {who}"
            return True, "started"
        if a == C.PAUSE:
            if self.state != S.RUNNING:
                return False, f"pause ignored: mission is {now}, not running"
            self.state, self.reason = S.PAUSED, f"paused by {who}{why}"
            return True, "paused"
        if a == C.RESUME:
            if self.state != S.PAUSED:
                return False, f"resume ignored: mission is {now}, not paused"
            self.state, self.reason = S.RUNNING, f"resumed by {who}"
            return True, "resumed"
        if a == C.ABORT:
            self.state, self.reason = S.ABORTED, f"aborted by {who}{why}"
            self._halt()
            return True, "aborted"
        # SET_GOAL: an empty goal would read as (0, 0), the start; refuse it rather than drive there.
        if not cmd.HasField("goal"):
            return False, "goal refused: the command carries no goal"
        x, y = cmd.goal.x, cmd.goal.y
        problem = goal_problem(x, y)
        if problem:
            return False, f"goal refused: {problem}"
        self.ctx.blackboard.set("goal", (x, y))
        self.ctx.blackboard.set("goal_source", who)
        return True, f"goal set to ({x:.2f}, {y:.2f}) m"

    def _check_map_frame(self, snapshot: InputSnapshot) -> None:
        """A pose in another map frame than the mission's (SLAM restarted and re-aligned) makes the
        goal, the path and the grid meaningless: the mission fails at once, the motors get zero."""
        pose = snapshot.pose
        if pose is None or not pose.map_id:
            return
        if self._map_id is None:
            self._map_id = pose.map_id
        elif pose.map_id != self._map_id and self.state in (S.RUNNING, S.PAUSED):
            self.state = S.FAILED
            self.reason = (f"the SLAM map frame changed ({self._map_id} -> {pose.map_id}: SLAM restarted); "
                           "the goal and the map are in the old frame")
            self._halt()

    def _halt(self) -> None:
        try:
            self.root.stop(Status.INVALID)
        except Exception as exc:  # noqa: BLE001 - a skill's terminate() failing must not stop the halt
            self.reason += f" (halt error: {type(exc).__name__}: {exc})"

    # --- tick ---------------------------------------------------------------------------------------
    def tick(self, snapshot: InputSnapshot) -> TickResult:
        self.tick_count += 1
        ctx = self.ctx
        ctx.inputs = snapshot
        ctx.out = TickOutputs()
        ctx.current_skill = None
        replies = tuple(self._apply_command(c.msg) for c in snapshot.commands)
        ctx.observe_motion()
        self._check_map_frame(snapshot)
        if self.state == S.RUNNING:
            try:
                self.root.tick_once()
            except Exception as exc:  # noqa: BLE001 - the boundary: fail the mission, zero the command
                skill = ctx.current_skill
                where = f" '{skill.name}' ({skill.where})" if skill is not None else ""
                self.state = S.FAILED
                self.reason = f"exception in skill{where}: {type(exc).__name__}: {exc}"
                ctx.out = TickOutputs()
                self._halt()
            else:
                if self.root.status == Status.SUCCESS:
                    self.state, self.reason = S.SUCCEEDED, "mission tree succeeded"
                elif self.root.status == Status.FAILURE:
                    self.state, self.reason = S.FAILED, _failure_reason(self._leaves)
        if self.state != S.RUNNING:  # paused, finished or idle: the motors get zero
            ctx.out.speed_mps = ctx.out.yaw_rate_rps = 0.0
            ctx.out.command_source = "executive:" + S.State.Name(self.state).lower()
        command = m.VelocityCommand(speed_mps=ctx.out.speed_mps, yaw_rate_rps=ctx.out.yaw_rate_rps,
                                    source=ctx.out.command_source or "executive:idle")
        command.timestamp.FromNanoseconds(snapshot.now_ns)
        if snapshot.pose is not None:  # the frame this decision saw: frame -> motor latency
            command.frame_stamp.CopyFrom(snapshot.pose.timestamp)
        snap = self._snapshot(snapshot, command)
        facts = self._status_facts(snapshot)
        key = (facts.state, facts.reason, facts.active_skill, self._replies)
        changed = key != self._last_status_key
        self._last_status_key = key
        return TickResult(self.tick_count, command, snap, facts, changed, ctx.out, replies)

    def _snapshot(self, snapshot: InputSnapshot, command: m.VelocityCommand) -> m.TreeSnapshot:
        shown = self._node_shown
        for i, b in enumerate(self.nodes):
            # The member's name (what .name returns, without the descriptor); an unset feedback is "".
            now = (b.status._name_, b.feedback_message or "", b.name)
            if now != shown[i]:
                shown[i] = now
                node = self._node_msgs[i]
                node.status, node.feedback, node.name = now
        self._show_inputs(snapshot)
        snap = m.TreeSnapshot()
        snap.CopyFrom(self._nodes_state)
        snap.tick, snap.mission, snap.root_status = self.tick_count, self.mission.name, self.root.status.name
        snap.timestamp.CopyFrom(command.timestamp)  # the tick's clock, as the command carries it
        for k, v in sorted(self.ctx.blackboard.take_changes().items()):
            snap.blackboard_changes.add(key=k, value=v)
        snap.command.CopyFrom(command)
        return snap

    def _show_inputs(self, snapshot: InputSnapshot) -> None:
        """Make the kept input references `snapshot.refs()`: most inputs (grid, tracking, floor) stay the
        same for many ticks, so only the references to new messages are rewritten, in place."""
        received = [*(r for _, r in sorted(snapshot.latest.items())), *snapshot.commands]
        says = [(r.topic, r.seq, r.stamp_ns, r.received_ns or 0, r.sender) for r in received]
        kept, shown = self._nodes_state.inputs, self._inputs_shown
        if len(says) != len(shown):  # an input or a command came or went: all anew
            del kept[:]
            kept.extend(input_ref(r) for r in received)
            self._inputs_shown = says
            return
        for i, now in enumerate(says):
            if now != shown[i]:
                shown[i] = now
                ref = kept[i]
                ref.topic, ref.seq, ref.stamp_ns, ref.received_ns, ref.sender = now

    def status(self, snapshot: InputSnapshot) -> m.MissionStatus:
        return self._status_facts(snapshot).message()

    def _status_facts(self, snapshot: InputSnapshot) -> StatusFacts:
        return StatusFacts(self.mission.name, self.state, self.reason, self.tick_count, self.ctx.counters["replans"],
                           snapshot.now_ns, _active_skill(self._leaves) if self.state == S.RUNNING else "",
                           self.last_reply, self.ctx.goal(), snapshot.robot_xy_yaw())

    @property
    def finished(self) -> bool:
        return self.state in _TERMINAL


def _active_skill(leaves: list[py_trees.behaviour.Behaviour]) -> str:
    running = [b.name for b in leaves if b.status == Status.RUNNING]
    return ", ".join(running)


def _failure_reason(leaves: list[py_trees.behaviour.Behaviour]) -> str:
    """The first failed leaf's own words: why the mission failed."""
    for b in leaves:
        if b.status == Status.FAILURE:
            text = b.feedback_message or "failed"
            return f"{b.name}: {text}"
    return "mission tree failed"
