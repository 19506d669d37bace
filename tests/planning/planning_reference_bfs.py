"""A plain deque BFS the planner tests compare against."""

from collections import deque

import numpy as np


def reference_moves(blocked: np.ndarray, start, goal) -> int | None:
    """Fewest 8-connected moves by a plain deque BFS (no corner cutting), or None."""
    height, width = blocked.shape
    dist = {start: 0}
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        if (r, c) == goal:
            return dist[(r, c)]
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr or dc) and 0 <= nr < height and 0 <= nc < width and not blocked[nr, nc]:
                    if dr and dc and (blocked[r + dr, c] or blocked[r, c + dc]):
                        continue
                    if (nr, nc) not in dist:
                        dist[(nr, nc)] = dist[(r, c)] + 1
                        queue.append((nr, nc))
    return None
