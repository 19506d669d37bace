"""The parts of benchmarks/soak.py: node processes, liveliness, the chaos node, the recording analysis.

Nothing here is a mock: every node is a `sk8o node ...` process, the chaos node is a Zenoh session on
the same isolated bus, and the analysis reads the MCAP file `sk8o record` wrote.
"""

from __future__ import annotations

import collections
import math
import os
import random
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import zenoh

from bus.envelope import BadEnvelopeError, Envelope
from bus.envelope import pack as pack_envelope
from bus.node import Bus, encoding_for, expected_encoding
from bus.wait import Liveliness, wait_for_subscriber  # noqa: F401 - soak.py imports them from here
from bus_schemas import sk8o_msgs_pb2 as m
from bus_schemas.registry import TOPICS
from common.recording import RecordingError, read_messages
from skills.safety_rules import AUDITED_TOPICS, STALE_POSE_S, TERMINAL, SafetyAuditor

REPO = Path(__file__).resolve().parents[1]
TRACEBACK = "Traceback (most recent call last)"


# --- processes ------------------------------------------------------------------------------------


_ALL: list["Proc"] = []


def kill_leftovers() -> None:
    """SIGKILL every process this soak started that still runs (an interrupted soak leaves none)."""
    for proc in _ALL:
        if proc.alive():
            proc.kill()


class Proc:
    """One node process; stdout and stderr go to files (grepped for tracebacks afterwards)."""

    def __init__(self, role: str, instance: int, argv: list[str], logdir: Path) -> None:
        self.role = role
        self.instance = instance
        self.argv = argv
        self.label = f"{role}#{instance}"
        self.stdout_path = logdir / f"{role}-{instance}.stdout"
        self.stderr_path = logdir / f"{role}-{instance}.stderr"
        env = dict(os.environ, PYTHONUNBUFFERED="1",
                   PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))
        with open(self.stdout_path, "wb") as out, open(self.stderr_path, "wb") as err:
            # A session of its own: a Ctrl-C on the soak does not reach the nodes behind its back.
            self.popen = subprocess.Popen(argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                          env=env, cwd=REPO, start_new_session=True)
        _ALL.append(self)
        self.started = time.time()
        self.killed = False  # SIGKILLed by the soak (fault injection)
        self.terminated = False  # asked to stop (SIGTERM) by the soak
        self.hung = False  # did not stop within the grace period after SIGTERM
        self.paused = False

    @property
    def pid(self) -> int:
        return self.popen.pid

    def alive(self) -> bool:
        return self.popen.poll() is None

    def kill(self) -> None:
        """SIGKILL (fault injection): the process gets no chance to clean up."""
        if self.alive():
            self.killed = True
            if self.paused:
                self.resume()
            os.kill(self.pid, signal.SIGKILL)
        self.popen.wait()

    def pause(self) -> None:
        if self.alive():
            os.kill(self.pid, signal.SIGSTOP)
            self.paused = True

    def resume(self) -> None:
        if self.paused and self.alive():
            os.kill(self.pid, signal.SIGCONT)
        self.paused = False

    def terminate(self, grace_s: float = 10.0) -> None:
        """SIGTERM and wait; a node that does not exit in ``grace_s`` is a hang (then SIGKILLed)."""
        if self.alive():
            self.resume()
            self.terminated = True
            os.kill(self.pid, signal.SIGTERM)
            try:
                self.popen.wait(timeout=grace_s)
            except subprocess.TimeoutExpired:
                self.hung = True
                os.kill(self.pid, signal.SIGKILL)
                self.popen.wait()

    def stdout_lines(self) -> list[str]:
        try:
            return self.stdout_path.read_text(errors="replace").splitlines()
        except FileNotFoundError:
            return []

    def crash(self) -> str:
        """Why this process counts as a crash ("" when it does not).

        A crash: it exited by itself (not killed by the soak) with a non-zero status, or with any
        status after SIGTERM other than 0, or it printed a Python traceback on stderr.
        """
        rc = self.popen.poll()
        why = []
        if rc is not None and not self.killed and not self.hung and rc != 0:
            status = f"died of {signal.Signals(-rc).name}" if rc < 0 else f"exit status {rc}"
            why.append(status + (" after SIGTERM" if self.terminated else " (exited by itself)"))
        text = self.stderr_path.read_text(errors="replace") if self.stderr_path.exists() else ""
        if TRACEBACK in text:
            tail = text[text.index(TRACEBACK):].strip().splitlines()
            why.append(f"traceback on stderr ({tail[-1][:160] if tail else '?'})")
        return "; ".join(why)


def sk8o_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "sk8o.cli", *args]


# --- liveliness -----------------------------------------------------------------------------------


# --- the chaos node -------------------------------------------------------------------------------

CHAOS_KINDS = ("duplicate", "reorder", "garbage", "wrong_type", "future_stamp")
# Topics the chaos node captures and re-publishes (camera frames are left alone: they are the world).
CHAOS_TOPICS = ("cmd/auto", "slam/pose", "slam/tracking", "map/grid", "cmd/motors", "perception/floor",
                "executive/status", "robot/state")
# Topics nobody publishes in this setup: only fabricated messages go there.
CHAOS_EMPTY_TOPICS = ("executive/command",)
FUTURE_S = 30.0
# The arbiter checks at 60 Hz: its gate closes up to one check period after the limit.
GATE_SLACK_S = 1.0 / 60.0
# A SLAM pose this far from the simulator's truth (map frame) is not drift: the frame moved.
WRONG_POSE_M = 0.5


@dataclass
class Captured:
    t_mono: float
    payload: bytes
    env: Envelope


@dataclass
class Injection:
    kind: str
    topic: str
    stamp_ns: int
    seq: int
    t_wall_ns: int
    replay: bool  # a copy of a real message (same stamp and seq as the original)
    note: str = ""


class Chaos:
    """A Zenoh session on the soak's bus that captures real messages and re-publishes them badly.

    - duplicate: the newest message of a topic again, 1-3 times, same envelope (stamp, seq, sender);
    - reorder: 1-5 older messages (0.2-2 s old) again, newest first, with their own envelopes;
    - garbage: random bytes with the topic's encoding (some with a broken envelope too);
    - wrong_type: a valid message of another topic's type, with that type's encoding;
    - future_stamp: a real message (or a harmless fabricated one) stamped 30 s in the future.
    Every injection is listed in ``injections``, so the analysis can tell them from the product's.
    """

    def __init__(self, bus: Bus, rng: random.Random) -> None:
        self.bus = bus
        self.rng = rng
        self._lock = threading.Lock()
        self.captured: dict[str, collections.deque] = {t: collections.deque(maxlen=90) for t in CHAOS_TOPICS}
        self.injections: list[Injection] = []
        self._injected_keys: set[tuple[str, int, int]] = set()
        self._pubs = {t: bus.session.declare_publisher(bus.key(t), encoding=encoding_for(TOPICS[t]))
                      for t in (*CHAOS_TOPICS, *CHAOS_EMPTY_TOPICS)}
        self._subs = [bus.session.declare_subscriber(bus.key(t), self._capture(t)) for t in CHAOS_TOPICS]
        self._seq = 0

    def _capture(self, topic: str):
        def on_sample(sample: zenoh.Sample) -> None:
            try:
                if str(sample.encoding) != expected_encoding(TOPICS[topic]):
                    return
                env = Envelope.decode(sample.attachment.to_bytes() if sample.attachment is not None else None)
                with self._lock:
                    if (topic, env.stamp_ns, env.seq) in self._injected_keys:
                        return  # our own injection coming back
                    self.captured[topic].append(Captured(time.monotonic(), sample.payload.to_bytes(), env))
            except (BadEnvelopeError, ValueError):
                return

        return on_sample

    def is_injected(self, topic: str, stamp_ns: int, seq: int) -> bool:
        with self._lock:
            return (topic, stamp_ns, seq) in self._injected_keys

    def _put(self, kind: str, topic: str, payload: bytes, stamp_ns: int, seq: int, sender: str,
             replay: bool, encoding: zenoh.Encoding | None = None, attachment: bytes | None = None,
             note: str = "") -> None:
        with self._lock:
            self._injected_keys.add((topic, stamp_ns, seq))
            self.injections.append(Injection(kind, topic, stamp_ns, seq, time.time_ns(), replay, note))
        att = attachment if attachment is not None else pack_envelope(stamp_ns, seq, sender.encode())
        self._pubs[topic].put(payload, encoding=encoding, attachment=att)

    def inject(self, kind: str, topic: str | None = None) -> str:
        """One injection of ``kind`` on ``topic`` (random when None); returns what was done."""
        rng = self.rng
        with self._lock:
            have = [t for t in CHAOS_TOPICS if self.captured[t]]
        if kind in ("duplicate", "reorder"):
            if not have:
                return ""
            topic = topic if topic in have else rng.choice(have)
        elif topic is None:
            topic = rng.choice(have + list(CHAOS_EMPTY_TOPICS)) if have else "executive/command"
        with self._lock:
            items = list(self.captured.get(topic, ()))
        sender = items[-1].env.sender if items else "operator"
        if kind == "duplicate":
            c = items[-1]
            n = rng.randint(1, 3)
            for _ in range(n):
                self._put(kind, topic, c.payload, c.env.stamp_ns, c.env.seq, c.env.sender, True)
            return f"{topic} seq {c.env.seq} x{n}"
        if kind == "reorder":
            now = time.monotonic()
            old = [c for c in items if 0.2 <= now - c.t_mono <= 2.0] or items[:-1] or items
            chosen = sorted(rng.sample(old, min(len(old), rng.randint(1, 5))), key=lambda c: -c.env.seq)
            for c in chosen:
                self._put(kind, topic, c.payload, c.env.stamp_ns, c.env.seq, c.env.sender, True)
            return f"{topic} seq {','.join(str(c.env.seq) for c in chosen)} after seq {items[-1].env.seq}"
        if kind == "garbage":
            payload = rng.randbytes(rng.randint(0, 256))
            stamp, seq = time.time_ns(), (items[-1].env.seq if items else self._next_seq())
            bad_env = rng.random() < 0.3
            att = rng.randbytes(rng.randint(0, 30)) if bad_env else None
            self._put(kind, topic, payload, stamp, seq, sender, False, attachment=att,
                      note="bad envelope" if bad_env else "")
            return f"{topic} {len(payload)} random bytes" + (" + random envelope" if bad_env else "")
        if kind == "wrong_type":
            other = rng.choice([t for t in TOPICS.values() if t.type_name != TOPICS[topic].type_name
                                and t.name != "camera/rgbd"])
            src = self.captured.get(other.name)
            payload = src[-1].payload if src else _default_payload(other.message_type)
            stamp, seq = time.time_ns(), self._next_seq()
            self._put(kind, topic, payload, stamp, seq, sender, False, encoding=encoding_for(other),
                      note=other.type_name)
            return f"{other.type_name} on {topic}"
        if kind == "future_stamp":
            stamp = time.time_ns() + int(FUTURE_S * 1e9)
            if items:
                c = items[-1]
                self._put(kind, topic, c.payload, stamp, c.env.seq, c.env.sender, False)
                return f"{topic} seq {c.env.seq} stamped +{FUTURE_S:g} s"
            cmd = m.OperatorCommand(action=m.OperatorCommand.NONE, sender="soak", request_id="soak-future")
            cmd.timestamp.FromNanoseconds(stamp)
            self._put(kind, topic, cmd.SerializeToString(), stamp, self._next_seq(), "operator", False)
            return f"{topic} (no-op command) stamped +{FUTURE_S:g} s"
        raise ValueError(kind)

    def _next_seq(self) -> int:
        self._seq += 1
        return self._seq

    def close(self) -> None:
        for s in self._subs:
            try:
                s.undeclare()
            except Exception:  # noqa: BLE001
                pass
        for p in self._pubs.values():
            try:
                p.undeclare()
            except Exception:  # noqa: BLE001
                pass


def _default_payload(message_type) -> bytes:
    msg = message_type()
    if hasattr(msg, "timestamp"):
        msg.timestamp.FromNanoseconds(time.time_ns())
    return msg.SerializeToString()


# --- analysis of a run's recording ----------------------------------------------------------------

# Who publishes each topic in the soak's topology (the recording has no sender column: MCAP keeps
# the envelope's stamp and sequence, and the topics with several senders name theirs in the payload).
SINGLE_SENDER = {
    "sim/truth": "sim", "robot/state": "sim", "clock": "sim",
    "slam/pose": "slam", "slam/tracking": "slam",
    "perception/floor": "perception", "perception/status": "perception", "map/grid": "perception",
    "perception/control": "executive", "plan/path": "executive", "cmd/auto": "executive",
    "executive/tree": "executive", "executive/status": "executive",
    "cmd/motors": "arbiter",
}


@dataclass
class StreamLoss:
    received: int = 0
    lost: int = 0  # sequence numbers missing outside injected network drops
    lost_in_drops: int = 0  # missing while the router was down (injected)
    restarts: int = 0


@dataclass
class RunAnalysis:
    messages: int = 0
    chaos_recorded: int = 0
    foreign: int = 0  # messages without an envelope that no injection accounts for
    contact_events: list[str] = field(default_factory=list)
    contact_log_ns: list[int] = field(default_factory=list)
    max_pose_error_m: float = 0.0
    moving_on_wrong_pose: int = 0  # non-zero cmd/motors while SLAM's pose was > WRONG_POSE_M off
    undecodable: list[str] = field(default_factory=list)
    violations: list[str] = field(default_factory=list)
    violation_notes: list["Violation"] = field(default_factory=list)
    loss: dict[tuple[str, str], StreamLoss] = field(default_factory=dict)
    result: str = "none"
    reason: str = ""
    contacts: int = 0
    slam_kill_to_zero: list[tuple[float, float | None, str]] = field(default_factory=list)  # (kill s, latency, note)
    dropped_by_receivers: collections.Counter = field(default_factory=collections.Counter)
    callback_errors: list[str] = field(default_factory=list)
    skew_warnings: int = 0  # (receiving node instance, sender) pairs that warned of clock skew
    motor_commands: int = 0
    moving_commands: int = 0

    def loss_totals(self) -> tuple[int, int, int]:
        rec = sum(s.received for s in self.loss.values())
        lost = sum(s.lost for s in self.loss.values())
        drops = sum(s.lost_in_drops for s in self.loss.values())
        return rec, lost, drops


def _sender_of(topic: str, msg) -> str:
    if topic == "diagnostics":
        return msg.node or "?"
    if topic == "log":
        return msg.name or "?"
    return SINGLE_SENDER.get(topic, "?")


def analyse_recording(path: Path, injections: list[Injection], outages: list[tuple[int, int]],
                      slam_kills: list[int], stop_ns: int) -> RunAnalysis:
    """Everything the soak reports about one run, from its MCAP file.

    ``injections``: the chaos node's messages (removed before judging the product: a forged or
    replayed message is not a command the product sent, and a replayed pose would fool the auditor's
    pose age); ``outages``: wall-time windows (ns) when the router was down; ``slam_kills``: wall
    times (ns) of SIGKILLs of the SLAM node; ``stop_ns``: when the soak began stopping the run.
    """
    out = RunAnalysis()
    replayed: collections.Counter = collections.Counter()
    forged: collections.Counter = collections.Counter()
    for inj in injections:
        (replayed if inj.replay else forged)[(inj.topic, inj.stamp_ns, inj.seq & 0xFFFFFFFF)] += 1
    seen: set = set()
    product: list[tuple[str, int, int, int, object]] = []  # topic, log ns, stamp ns, seq, msg
    no_envelope = collections.Counter(inj.topic for inj in injections if inj.note == "bad envelope")
    for rec in read_messages(path):
        out.messages += 1
        if rec.seq == 0:
            # No sk8o envelope (the recorder writes sequence 0 and its receive time): no product
            # publisher sends that, only the chaos node's garbage with a random attachment.
            if no_envelope[rec.topic] > 0:
                no_envelope[rec.topic] -= 1
                out.chaos_recorded += 1
            else:
                out.foreign += 1
            continue
        key = (rec.topic, rec.publish_time_ns, rec.seq)
        if forged.get(key, 0) > 0:
            forged[key] -= 1
            out.chaos_recorded += 1
            continue
        if key in seen and replayed.get(key, 0) > 0:
            replayed[key] -= 1
            out.chaos_recorded += 1
            continue
        seen.add(key)
        try:
            msg = rec.decode()
        except RecordingError as exc:
            out.undecodable.append(str(exc)[:160])
            continue
        product.append((rec.topic, rec.log_time_ns, rec.publish_time_ns, rec.seq, msg))

    auditor = SafetyAuditor()
    audited = set(AUDITED_TOPICS)
    last: dict[tuple[str, str], tuple[int, int]] = {}  # stream -> (seq, log ns)
    diag_last: dict[tuple[str, int], object] = {}  # (node, instance) -> last diagnostics
    diag_instance: dict[str, tuple[int, float]] = {}
    motors: list[tuple[int, float, float]] = []
    slam_poses: list[int] = []
    terminal: tuple[str, str] | None = None
    pose_log: dict[int, int] = {}  # pose data stamp -> when the recorder got it
    tracking_log_ns: int | None = None
    last_pose_xy = "none"
    truth_xy: tuple[float, float] | None = None
    pose_error_m = 0.0  # newest SLAM pose against the simulator's truth at that time, map frame
    skew_warned: set = set()
    for topic, log_ns, stamp_ns, seq, msg in product:
        if topic in audited:
            before = len(auditor.violations)
            auditor.offer(topic, msg, log_ns)
            for text in auditor.violations[before:]:
                out.violation_notes.append(_explain(text, log_ns, stamp_ns, msg, auditor, pose_log,
                                                    tracking_log_ns))
            if topic == "slam/pose":
                pose_log[msg.timestamp.ToNanoseconds()] = log_ns
            elif topic == "slam/tracking":
                tracking_log_ns = log_ns
        sender = _sender_of(topic, msg)
        stream = (sender, topic)
        st = out.loss.setdefault(stream, StreamLoss())
        st.received += 1
        prev = last.get(stream)
        if prev is not None:
            if seq <= prev[0]:
                st.restarts += 1  # a restarted node counts from 1 again: a new stream, not a loss
            elif seq > prev[0] + 1:
                missing = seq - prev[0] - 1
                if any(a <= log_ns and prev[1] <= b for a, b in outages):
                    st.lost_in_drops += missing
                else:
                    st.lost += missing
        last[stream] = (seq, log_ns)
        if topic == "cmd/motors":
            motors.append((log_ns, msg.speed_mps, msg.yaw_rate_rps))
            if (msg.speed_mps != 0.0 or msg.yaw_rate_rps != 0.0) and pose_error_m > WRONG_POSE_M:
                out.moving_on_wrong_pose += 1
        elif topic == "slam/pose":
            slam_poses.append(log_ns)
            last_pose_xy = f"({msg.robot.x_m:.2f}, {msg.robot.y_m:.2f})"
            if truth_xy is not None:
                pose_error_m = math.hypot(msg.robot.x_m - truth_xy[0], msg.robot.y_m - truth_xy[1])
                out.max_pose_error_m = max(out.max_pose_error_m, pose_error_m)
        elif topic == "executive/status":
            # The mission's end, or its state when the soak stopped the run (the executive's own
            # status on SIGTERM, ABORTED "executive stopped", comes after that and is not a result).
            if terminal is None and msg.state in TERMINAL and log_ns <= stop_ns + 5_000_000_000 \
                    and not (msg.state == m.MissionStatus.ABORTED and log_ns > stop_ns):
                terminal = (m.MissionStatus.State.Name(msg.state), msg.reason)
            if log_ns <= stop_ns:
                out.result, out.reason = m.MissionStatus.State.Name(msg.state), msg.reason
        elif topic == "sim/truth":
            truth_xy = (msg.robot_map.x_m, msg.robot_map.y_m)
            if msg.collisions > out.contacts:
                out.contact_events.append(
                    f"contact {msg.collisions} with {msg.contact_obstacle or '?'} at world ({msg.robot_world.x_m:.2f}, "
                    f"{msg.robot_world.y_m:.2f}), map ({msg.robot_map.x_m:.2f}, {msg.robot_map.y_m:.2f}); "
                    f"SLAM's pose then {last_pose_xy}")
                out.contact_log_ns.append(log_ns)
            out.contacts = max(out.contacts, msg.collisions)
        elif topic == "diagnostics":
            inst = diag_instance.get(msg.node)
            if inst is None or msg.uptime_s + 0.5 < inst[1]:
                inst = (0 if inst is None else inst[0] + 1, msg.uptime_s)
            diag_instance[msg.node] = (inst[0], msg.uptime_s)
            diag_last[(msg.node, inst[0])] = msg
            for w in msg.warnings:
                if w.startswith("clock skew"):
                    skew_warned.add((msg.node, inst[0], w.split("'")[1] if "'" in w else w))
    if terminal is not None:
        out.result, out.reason = terminal
    out.skew_warnings = len(skew_warned)
    out.violations = list(auditor.violations)
    out.motor_commands = len(motors)
    out.moving_commands = sum(1 for _, s, w in motors if s != 0.0 or w != 0.0)
    for (node, inst), d in sorted(diag_last.items()):
        for t in d.topics:
            for reason in ("malformed", "wrong_type", "future_stamp", "refused"):
                out.dropped_by_receivers[reason] += getattr(t, reason)
            if t.callback_errors:
                out.callback_errors.append(f"{node}#{inst} {t.topic}: {t.callback_errors} ({t.last_error[:120]})")
    out.slam_kill_to_zero = [_kill_to_zero(k, motors, slam_poses) for k in slam_kills]
    return out


@dataclass
class Violation:
    """One auditor finding with what the recording says about when the command was sent."""

    text: str
    log_ns: int  # when the recorder got the command (what the auditor judges on)
    sent_ns: int  # the command's envelope stamp: the arbiter's clock when it published it
    pose_stamp_ns: int | None  # data stamp of the newest pose the auditor had seen
    pose_log_ns: int | None  # when the recorder got that pose
    speed_mps: float
    yaw_rate_rps: float
    tracking: str = ""  # the newest slam/tracking state the auditor had seen
    tracking_log_ns: int | None = None  # when the recorder got it

    @property
    def late_s(self) -> float:
        return (self.log_ns - self.sent_ns) / 1e9

    @property
    def pose_age_at_send_s(self) -> float | None:
        return None if self.pose_stamp_ns is None else (self.sent_ns - self.pose_stamp_ns) / 1e9

    @property
    def pose_received_age_at_send_s(self) -> float | None:
        """Seconds from the recorder's receipt of that pose to the command's send time (the arbiter
        receives poses through the same router: its pose gate measures about this)."""
        return None if self.pose_log_ns is None else (self.sent_ns - self.pose_log_ns) / 1e9

    @property
    def category(self) -> str:
        """What the recording says about a stale-pose finding:
        'recorded late': the pose was fresh when the arbiter sent the command; only the recorder got
        the command late (a burst after a stalled link);
        'receipt-time gate': the pose's data was older than the limit at send time, but it had been
        received less than the limit before (the arbiter's gate is on receipt: SLAM's latency on top);
        'tracking without pose': no pose for longer than the limit, but SLAM kept sending
        slam/tracking OK (which the arbiter counts as a live pose source);
        'stale at send': older than the limit by data stamp and by receipt when it was sent;
        'unsafe': any other rule."""
        if "pose older than" not in self.text:
            return "unsafe"
        age = self.pose_age_at_send_s
        if age is not None and age <= STALE_POSE_S:
            return "recorded late"
        received = self.pose_received_age_at_send_s
        if received is not None and received <= STALE_POSE_S + GATE_SLACK_S:
            return "receipt-time gate"
        if (self.tracking in ("OK", "RELOCALISED") and self.tracking_log_ns is not None
                and self.sent_ns - self.tracking_log_ns <= STALE_POSE_S * 1e9):
            return "tracking without pose"
        return "stale at send"

    def describe(self, t0_ns: int) -> str:
        age = self.pose_age_at_send_s
        rx = self.pose_received_age_at_send_s
        pose = "no pose" if age is None else (f"pose data stamp {age:.3f} s old when sent, "
                                              f"received {rx:.3f} s before" if rx is not None else
                                              f"pose data stamp {age:.3f} s old when sent")
        if self.category == "tracking without pose":
            pose += (f"; slam/tracking {self.tracking} received {(self.sent_ns - self.tracking_log_ns) / 1e9:.3f} s "
                     f"before")
        return (f"+{(self.log_ns - t0_ns) / 1e9:.2f} s: {self.text.split(': ', 1)[-1]} "
                f"(cmd {self.speed_mps:.3f} m/s {self.yaw_rate_rps:.3f} rad/s, sent {self.late_s:.3f} s before "
                f"it was recorded, {pose}) -> {self.category}")


def _explain(text: str, log_ns: int, stamp_ns: int, msg, auditor: SafetyAuditor,
             pose_log: dict[int, int], tracking_log_ns: int | None) -> Violation:
    pose = auditor._pose_stamp_ns  # the auditor's own view (read only)
    state = "" if auditor._tracking is None else m.TrackingStatus.State.Name(auditor._tracking)
    return Violation(text, log_ns, stamp_ns, pose, pose_log.get(pose) if pose is not None else None,
                     float(msg.speed_mps), float(msg.yaw_rate_rps), state, tracking_log_ns)


def _kill_to_zero(kill_ns: int, motors: list[tuple[int, float, float]], poses: list[int]):
    """(kill time s, seconds from the SLAM kill to the first zero motor command or None, note).

    Measured on the recorder's clock (the soak's machine clock too) when the robot was moving at the
    kill; the note says whether it moved again before the restarted SLAM's first pose.
    """
    before = [c for c in motors if c[0] <= kill_ns]
    if not before or (before[-1][1] == 0.0 and before[-1][2] == 0.0):
        return kill_ns / 1e9, None, "already at zero"
    back = next((p for p in poses if p > kill_ns), None)  # the restarted SLAM's first pose
    window = [c for c in motors if c[0] > kill_ns and (back is None or c[0] < back)]
    first_zero = next((i for i, c in enumerate(window) if c[1] == 0.0 and c[2] == 0.0), None)
    if first_zero is None:
        return kill_ns / 1e9, None, "no zero motor command recorded after the kill"
    again = sum(1 for c in window[first_zero:] if c[1] != 0.0 or c[2] != 0.0)
    note = "moving at the kill" + (f"; moved again ({again} non-zero commands) before SLAM's next pose"
                                   if again else "")
    return kill_ns / 1e9, (window[first_zero][0] - kill_ns) / 1e9, note
