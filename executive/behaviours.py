"""Tree nodes that py_trees does not ship in the form sk8o needs.

py_trees' own Timeout reads the wall clock; these read the executive's clock (through the context) so
a tick stays a pure function of its inputs. `Guard` ticks a condition before its child every tick and
halts the child the moment the condition is not SUCCESS.
"""

from __future__ import annotations

import typing

import py_trees
from py_trees.common import Status

from skills.context import ExecutiveContext


class ClockTimeout(py_trees.decorators.Decorator):
    """FAILURE (child halted) when the child is still RUNNING after ``duration_s`` of executive time."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, ctx: ExecutiveContext,
                 duration_s: float) -> None:
        super().__init__(name=name, child=child)
        self.ctx = ctx
        self.duration_ns = int(duration_s * 1e9)
        self._start_ns = 0

    def initialise(self) -> None:
        self._start_ns = self.ctx.now_ns

    def update(self) -> Status:
        if self.decorated.status == Status.RUNNING and self.ctx.now_ns - self._start_ns >= self.duration_ns:
            self.decorated.stop(Status.INVALID)
            self.feedback_message = f"timed out after {self.duration_ns / 1e9:.1f} s"
            return Status.FAILURE
        self.feedback_message = self.decorated.feedback_message
        return self.decorated.status


class Rate(py_trees.behaviour.Behaviour):
    """Ticks its child at most once per period; in between it reports the child's last status.

    On a skipped tick the child is not ticked at all, so it produces nothing: a driving skill under
    `rate` sends no command on those ticks, which the executive turns into zero (the robot would
    stutter). `rate` is for planning, checks and logging, not for `follow_carrot` or `back_up`.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, ctx: ExecutiveContext,
                 period_s: float) -> None:
        super().__init__(name)
        self.ctx = ctx
        self.period_ns = int(period_s * 1e9)
        self.children = [child]
        child.parent = self
        self.decorated = child
        self._next_ns = 0

    def initialise(self) -> None:
        self._next_ns = self.ctx.now_ns

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        if self.status != Status.RUNNING:
            self.initialise()
        if self.ctx.now_ns >= self._next_ns:
            self._next_ns += self.period_ns * max(1, (self.ctx.now_ns - self._next_ns) // self.period_ns + 1)
            yield from self.decorated.tick()
        self.status = self.decorated.status if self.decorated.status != Status.INVALID else Status.RUNNING
        self.feedback_message = self.decorated.feedback_message
        if self.status != Status.RUNNING:
            self.stop(self.status)
        yield self

    def update(self) -> Status:
        """Not used: ``tick`` decides; py_trees requires every behaviour to define it."""
        return self.status

    def stop(self, new_status: Status = Status.INVALID) -> None:
        if new_status == Status.INVALID and self.decorated.status != Status.INVALID:
            self.decorated.stop(Status.INVALID)
        super().stop(new_status)


class Guard(py_trees.composites.Composite):
    """Condition first, every tick; the child runs only while the condition is SUCCESS.

    Condition RUNNING (e.g. waiting for relocalisation) or FAILURE halts a running child at once and
    the guard reports the condition's status. This is how safety guards wrap the driving branch.
    """

    def __init__(self, name: str, condition: py_trees.behaviour.Behaviour,
                 child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name=name, children=[condition, child])

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        condition, child = self.children
        if self.status != Status.RUNNING:
            for c in self.children:
                if c.status != Status.INVALID:
                    c.stop(Status.INVALID)
            self.initialise()
        yield from condition.tick()
        if condition.status == Status.SUCCESS:
            self.current_child = child
            yield from child.tick()
            new_status = child.status
            self.feedback_message = child.feedback_message
        else:
            if child.status == Status.RUNNING:
                child.stop(Status.INVALID)
            self.current_child = condition
            new_status = condition.status
            self.feedback_message = f"held by {condition.name}: {condition.feedback_message}"
        if new_status == Status.RUNNING:
            self.status = new_status
        else:
            for c in self.children:
                if c.status == Status.RUNNING:
                    c.stop(Status.INVALID)
            self.stop(new_status)
        yield self


class Recovery(py_trees.composites.Composite):
    """Nav2's RecoveryNode: the child, and between its failed attempts the recovery branch.

    Ticks the child; SUCCESS when it succeeds. When it fails and fewer than ``attempts`` have been
    made, the child is halted (zero command), the recovery branch runs to its end - whatever it
    returns, so a recovery action that cannot help (no trail to back up along) does not end the
    mission - and then the child starts afresh. After the last failed attempt: FAILURE, with the
    child's failed skills left as they are, so the mission's reason is the child's own.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour,
                 recovery: py_trees.behaviour.Behaviour, attempts: int) -> None:
        super().__init__(name=name, children=[child, recovery])
        self.attempts = int(attempts)
        self.failures = 0
        self._recovering = False

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        child, recovery = self.children
        if self.status != Status.RUNNING:
            for c in self.children:
                if c.status != Status.INVALID:
                    c.stop(Status.INVALID)
            self.failures = 0
            self._recovering = False
            self.initialise()
        new_status = Status.RUNNING
        if not self._recovering:
            self.current_child = child
            yield from child.tick()
            if child.status == Status.FAILURE:
                self.failures += 1
                reason = _failed_leaf_text(child)
                if self.failures >= self.attempts:
                    self.feedback_message = f"gave up after {self.failures} attempts: {reason}"
                    new_status = Status.FAILURE
                else:
                    self.feedback_message = f"attempt {self.failures} of {self.attempts} failed ({reason}); recovering"
                    self._recovering = True
                    child.stop(Status.INVALID)
            else:
                new_status = child.status
                self.feedback_message = child.feedback_message
        if self._recovering:
            self.current_child = recovery
            yield from recovery.tick()
            if recovery.status != Status.RUNNING:
                self._recovering = False
                recovery.stop(Status.INVALID)
                self.feedback_message = f"recovered after attempt {self.failures}; trying again"
        self.status = new_status
        if new_status != Status.RUNNING:
            for c in self.children:
                if c.status == Status.RUNNING:
                    c.stop(Status.INVALID)
            self.stop(new_status)  # a composite's stop keeps finished children's statuses
        yield self


def _failed_leaf_text(root: py_trees.behaviour.Behaviour) -> str:
    for b in root.iterate():
        if not b.children and b.status == Status.FAILURE:
            return f"{b.name}: {b.feedback_message or 'failed'}"
    return f"{root.name} failed"
