"""Faults injected into a lockstep run: dead nodes, lost or late topics, skewed clocks, a covered lens.

The lockstep runner (sim/scenario.py) asks this object, message by message and step by step, what the
faults allow; scenario events (scenarios/events.py) set them. Everything is on the sim clock, so a run
with faults is as repeatable as one without. A fault that ends (``for_s``) ends on its own; a killed
node stays dead until it is restarted.

What each fault means, as the robot would see it:
- a dead node publishes nothing; a restarted one comes back with its state lost (a new process);
- a dropped topic's messages never reach the bus (nor the recorder, which is just another subscriber);
- a delayed topic's messages reach everyone ``delay`` later, in their order, with their original stamps;
- a skewed node stamps everything it sends ``skew`` off the sim clock (header stamp and ``timestamp``).
"""

from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any

NODES = ("perception", "executive", "arbiter")
"""The nodes of the lockstep stack a fault can kill (the simulator is the world: it cannot)."""

ROUTED_TOPICS = ("slam/pose", "slam/tracking", "map/grid", "perception/floor", "perception/status", "robot/state")
"""The topics a fault can drop or delay: what perception and the motor board send to the executive and
the arbiter (the executive's own outputs go to the arbiter in the same tick and are not routed)."""

FOREVER_NS = 2**62


@dataclass
class Window:
    """A fault active from its start until ``until_ns`` (sim time) with one value (a delay, a skew)."""

    until_ns: int
    value_ns: int = 0


@dataclass(order=True)
class HeldMessage:
    """A delayed message waiting for its release time; ``order`` keeps publication order on ties."""

    release_ns: int
    order: int
    node: str = field(compare=False)
    topic: str = field(compare=False)
    msg: Any = field(compare=False)
    stamp_ns: int = field(compare=False)
    to_executive: bool = field(compare=False)


@dataclass
class RunFaults:
    dead: set[str] = field(default_factory=set)
    restarted: list[str] = field(default_factory=list)  # nodes to make anew at the next step
    dropped: dict[str, Window] = field(default_factory=dict)  # topic -> until
    delayed: dict[str, Window] = field(default_factory=dict)  # topic -> until, delay
    skewed: dict[str, Window] = field(default_factory=dict)  # node -> until, skew
    covered_until_ns: int = -1
    drops: Counter[str] = field(default_factory=Counter)  # messages lost per topic
    delays: Counter[str] = field(default_factory=Counter)  # messages held per topic
    held: deque[HeldMessage] = field(default_factory=deque)
    _order: int = 0

    # --- set by events ------------------------------------------------------------------------
    def kill(self, node: str) -> None:
        _check_node(node)
        self.dead.add(node)

    def restart(self, node: str) -> None:
        _check_node(node)
        self.dead.discard(node)
        self.restarted.append(node)

    def drop(self, topic: str, now_ns: int, for_ns: int | None) -> None:
        _check_topic(topic)
        self.dropped[topic] = Window(_until(now_ns, for_ns))

    def delay(self, topic: str, by_ns: int, now_ns: int, for_ns: int | None) -> None:
        if by_ns <= 0:
            raise ValueError(f"a delay must be positive, got {by_ns / 1e9} s")
        _check_topic(topic)
        self.delayed[topic] = Window(_until(now_ns, for_ns), by_ns)

    def skew(self, node: str, by_ns: int, now_ns: int, for_ns: int | None) -> None:
        _check_node(node)
        self.skewed[node] = Window(_until(now_ns, for_ns), by_ns)

    def cover(self, now_ns: int, for_ns: int) -> None:
        self.covered_until_ns = max(self.covered_until_ns, now_ns + for_ns)

    # --- asked by the runner ------------------------------------------------------------------
    def alive(self, node: str) -> bool:
        return node not in self.dead

    def covered(self, now_ns: int) -> bool:
        return now_ns < self.covered_until_ns

    def skew_ns(self, node: str, now_ns: int) -> int:
        window = self.skewed.get(node)
        return window.value_ns if window is not None and now_ns < window.until_ns else 0

    def route(self, node: str, topic: str, msg: Any, stamp_ns: int, to_executive: bool, now_ns: int) -> bool:
        """True when the message goes out now; False when it is dropped or held for later."""
        window = self.dropped.get(topic)
        if window is not None and now_ns < window.until_ns:
            self.drops[topic] += 1
            return False
        window = self.delayed.get(topic)
        if window is not None and now_ns < window.until_ns:
            self.delays[topic] += 1
            self._order += 1
            self.held.append(HeldMessage(now_ns + window.value_ns, self._order, node, topic, msg, stamp_ns,
                                         to_executive))
            return False
        return True

    def due(self, now_ns: int) -> list[HeldMessage]:
        """The held messages whose time has come, in publication order (a delay never reorders a topic)."""
        out: list[HeldMessage] = []
        while self.held and self.held[0].release_ns <= now_ns:
            out.append(self.held.popleft())
        return out

    def take_restarted(self) -> list[str]:
        nodes, self.restarted = self.restarted, []
        return nodes

    def counts(self) -> dict[str, int]:
        """Messages dropped and delayed per topic, for the summary."""
        return {**{f"dropped {t}": n for t, n in self.drops.items()},
                **{f"delayed {t}": n for t, n in self.delays.items()}}


def _until(now_ns: int, for_ns: int | None) -> int:
    return FOREVER_NS if for_ns is None else now_ns + for_ns


def _check_node(node: str) -> None:
    if node not in NODES:
        raise ValueError(f"no node '{node}' in the lockstep stack; expected one of {', '.join(NODES)}")


def _check_topic(topic: str) -> None:
    if topic not in ROUTED_TOPICS:
        raise ValueError(f"topic '{topic}' cannot be dropped or delayed; expected one of {', '.join(ROUTED_TOPICS)}")
