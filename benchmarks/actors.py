"""What a walking person costs the lockstep simulator: ms per SimCore step in 'lab' at 320x240.

Goal: one moving actor adds at most ~1 ms to a step (dynamics + contacts + render). Two cores run the
same drive side by side, one with the actor, and are stepped alternately so that load on the machine
hits both alike; the figure is the median of the per-step differences. The actor walks across the
view (it hides some of the room, so rendering may even get cheaper) or behind the robot, out of view
(what the bookkeeping alone costs: placing it, the contact check, moving its cylinder in the renderer).

Run: python3 benchmarks/actors.py [--steps N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import cv2

from common.camera import D455_640x480
from sim.actors import Actor
from sim.node import SimCore
from sim.world import load_world

GOAL_EXTRA_MS = 1.0
ACTORS = {
    "in view": Actor("walker", ((3.0, 3.8), (3.0, 2.2)), 1.0, mode="back_and_forth"),
    "behind the robot": Actor("walker", ((0.4, 4.0), (0.4, 2.0)), 1.0, mode="back_and_forth"),
}


def paired_step_ms(actor: Actor, steps: int) -> tuple[float, float, float]:
    """(median ms per step without, with the actor, median of the per-step differences)."""
    world = load_world("lab")
    intrinsics = D455_640x480.scaled(320, 240)
    plain = SimCore(world, intrinsics=intrinsics, seed=0)
    walked = SimCore(world, intrinsics=intrinsics, seed=0)
    walked.add_actor(actor)
    without, with_actor = [], []
    command = (0.0, 0.0)  # standing at the start, facing east: "in view" stays in view, "behind" behind
    for k in range(steps):
        for core, out in ((plain, without), (walked, with_actor)) if k % 2 else ((walked, with_actor),
                                                                                   (plain, without)):
            t0 = time.perf_counter()
            core.step(command, 1.0 / 15.0)
            out.append((time.perf_counter() - t0) * 1e3)
    warm = slice(10, None)
    diffs = [b - a for a, b in zip(without[warm], with_actor[warm], strict=True)]
    return statistics.median(without[warm]), statistics.median(with_actor[warm]), statistics.median(diffs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400, help="steps per run (default 400)")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    worst = 0.0
    for where, actor in ACTORS.items():
        without, with_actor, extra = paired_step_ms(actor, args.steps)
        worst = max(worst, extra)
        print(f"actor {where:<17} {without:6.2f} ms/step without, {with_actor:6.2f} with: {extra:+.3f} ms")
    print(f"goal: at most {GOAL_EXTRA_MS:.1f} ms more per step -> {'ok' if worst <= GOAL_EXTRA_MS else 'MISSED'}")


if __name__ == "__main__":
    main()
