"""The behaviour tree of one tick as a picture: a tidy layout, its JSON, and a PNG drawn with OpenCV.

One layout serves every renderer: the tree page draws it as SVG in the browser, `write_png` draws it
with OpenCV for `sk8o inspect --at T --png`, so both show the same boxes in the same places. The
layout is a tidy tree: each subtree is packed against its left sibling as closely as the boxes of
every level allow, and a parent sits centred over its first and last child. Small trees are laid out
top-down (parents above children, siblings left to right); a tree too wide for that (a shipped
mission has 25+ nodes and a dozen leaves) is turned left-to-right (parents left of children,
siblings top to bottom), which keeps boxes at a readable size on a screen.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m

TOP_DOWN = "top-down"
LEFT_RIGHT = "left-right"
STATUSES = ("SUCCESS", "FAILURE", "RUNNING", "INVALID")
# Status colours as RGB (the page uses them as CSS colours too, from the layout JSON).
STATUS_RGB = {"SUCCESS": (46, 160, 67), "FAILURE": (215, 38, 38), "RUNNING": (240, 170, 0),
              "INVALID": (150, 150, 150)}
STATUS_TINT_RGB = {"SUCCESS": (212, 240, 214), "FAILURE": (250, 210, 210), "RUNNING": (255, 236, 190),
                   "INVALID": (235, 235, 235)}

BOX_H = 60
BOX_W = {TOP_DOWN: 170, LEFT_RIGHT: 236}
SIBLING_GAP = 14  # between neighbouring boxes of one level
LEVEL_GAP = {TOP_DOWN: 46, LEFT_RIGHT: 48}  # between a parent's level and its children's
MARGIN = 16
SCREEN_W, SCREEN_H = 1600, 1000  # the screen "auto" orientation fits a tree to
CHAR_W = 7  # budget per character (the page's monospace font and OpenCV's Hershey font fit in it)
TEXT_PAD = 10  # left padding of a box's text (after the status stripe)
FEEDBACK_LINES = 2


@dataclass
class NodeBox:
    """One behaviour and its box; ``lines`` is the text drawn in it (title, then feedback)."""

    id: int
    parent_id: int
    name: str
    kind: str
    status: str
    feedback: str
    depth: int
    x: float
    y: float
    w: float
    h: float
    lines: list[str]


@dataclass
class Edge:
    parent: int
    child: int
    points: list[tuple[float, float]]  # an elbow polyline from the parent's box to the child's


@dataclass
class TreeLayout:
    """A snapshot laid out; ``to_json()`` is what `/api/tree` serves."""

    orientation: str
    width: float
    height: float
    tick: int
    mission: str
    root_status: str
    stamp_ns: int
    nodes: list[NodeBox] = field(default_factory=list)
    edges: list[Edge] = field(default_factory=list)

    def to_json(self) -> dict:
        doc = asdict(self)
        doc["colours"] = {s: "#%02x%02x%02x" % STATUS_RGB[s] for s in STATUSES}
        doc["tints"] = {s: "#%02x%02x%02x" % STATUS_TINT_RGB[s] for s in STATUSES}
        return doc

    def box(self, name: str) -> NodeBox:
        """The first node called ``name`` (tests and tools look boxes up by name)."""
        return next(b for b in self.nodes if b.name == name)


# --- layout -------------------------------------------------------------------------------------------
def layout_tree(snap: m.TreeSnapshot, orientation: str = "auto") -> TreeLayout:
    """The snapshot's tree laid out tidily; ``orientation`` is "auto", TOP_DOWN or LEFT_RIGHT.

    "auto" picks the one that shows the boxes largest on a screen (top-down when both fit).
    """
    if orientation == "auto":
        down, right = _layout(snap, TOP_DOWN), _layout(snap, LEFT_RIGHT)
        return down if _screen_scale(down) >= _screen_scale(right) else right
    if orientation not in (TOP_DOWN, LEFT_RIGHT):
        raise ValueError(f"orientation must be auto, {TOP_DOWN} or {LEFT_RIGHT}, not {orientation!r}")
    return _layout(snap, orientation)


def _screen_scale(layout: TreeLayout) -> float:
    return min(1.0, SCREEN_W / max(layout.width, 1.0), SCREEN_H / max(layout.height, 1.0))


def _layout(snap: m.TreeSnapshot, orientation: str) -> TreeLayout:
    nodes = {n.id: n for n in snap.nodes}
    children: dict[int, list[int]] = {}
    for n in snap.nodes:
        parent = n.parent_id if n.parent_id in nodes and n.parent_id != n.id else 0
        children.setdefault(parent, []).append(n.id)
    w, h = BOX_W[orientation], BOX_H
    breadth, step = (w, h + LEVEL_GAP[orientation]) if orientation == TOP_DOWN else (h, w + LEVEL_GAP[orientation])
    # The roots hang under a virtual node 0, so several roots (or orphans) are packed side by side too.
    offsets, _ = _pack(0, children, breadth, set())
    placed = {i: b for i, b in offsets.items() if i != 0}
    lo = min(placed.values(), default=0.0) - breadth / 2
    depth_of = _depths(children)
    boxes: list[NodeBox] = []
    for n in snap.nodes:
        if n.id not in placed:
            continue  # part of a parent cycle: not reachable from a root
        along = placed[n.id] - lo - breadth / 2 + MARGIN
        across = (depth_of[n.id] - 1) * step + MARGIN
        x, y = (along, across) if orientation == TOP_DOWN else (across, along)
        boxes.append(NodeBox(n.id, n.parent_id, n.name, n.kind, n.status or "INVALID", n.feedback,
                             depth_of[n.id] - 1, x, y, w, h, box_lines(n.name, n.kind, n.feedback, w)))
    by_id = {b.id: b for b in boxes}
    edges = [Edge(b.parent_id, b.id, _elbow(by_id[b.parent_id], b, orientation))
             for b in boxes if b.parent_id in by_id]
    width = max((b.x + b.w for b in boxes), default=0.0) + MARGIN
    height = max((b.y + b.h for b in boxes), default=0.0) + MARGIN
    return TreeLayout(orientation, width, height, int(snap.tick), snap.mission, snap.root_status,
                      snap.timestamp.ToNanoseconds(), boxes, edges)


def _depths(children: dict[int, list[int]]) -> dict[int, int]:
    depth = {0: 0}
    stack = [0]
    while stack:
        i = stack.pop()
        for c in children.get(i, []):
            if c not in depth:
                depth[c] = depth[i] + 1
                stack.append(c)
    return depth


Contour = list[tuple[float, float]]  # per level below a subtree's root: (lowest, highest) breadth edge


def _pack(node: int, children: dict[int, list[int]], breadth: float,
          seen: set[int]) -> tuple[dict[int, float], Contour]:
    """Centres along the breadth axis of ``node``'s subtree relative to its own centre, and its contour."""
    seen.add(node)
    kids = [c for c in children.get(node, []) if c not in seen]
    half = breadth / 2 if node != 0 else 0.0
    if not kids:
        return {node: 0.0}, [(-half, half)]
    offsets: dict[int, float] = {}
    merged: Contour = []
    centres: list[float] = []
    for c in kids:
        sub, contour = _pack(c, children, breadth, seen)
        shift = 0.0
        if merged:
            shift = max(merged[d][1] - contour[d][0] + SIBLING_GAP for d in range(min(len(merged), len(contour))))
        for i, v in sub.items():
            offsets[i] = v + shift
        for d, (a, b) in enumerate(contour):
            if d < len(merged):
                merged[d] = (min(merged[d][0], a + shift), max(merged[d][1], b + shift))
            else:
                merged.append((a + shift, b + shift))
        centres.append(shift)
    middle = (centres[0] + centres[-1]) / 2
    offsets = {i: v - middle for i, v in offsets.items()}
    offsets[node] = 0.0
    return offsets, [(-half, half)] + [(a - middle, b - middle) for a, b in merged]


def _elbow(parent: NodeBox, child: NodeBox, orientation: str) -> list[tuple[float, float]]:
    if orientation == TOP_DOWN:
        px, py, cx, cy = parent.x + parent.w / 2, parent.y + parent.h, child.x + child.w / 2, child.y
        mid = (py + cy) / 2
        return [(px, py), (px, mid), (cx, mid), (cx, cy)]
    px, py, cx, cy = parent.x + parent.w, parent.y + parent.h / 2, child.x, child.y + child.h / 2
    mid = (px + cx) / 2
    return [(px, py), (mid, py), (mid, cy), (cx, cy)]


# --- text ---------------------------------------------------------------------------------------------
def box_lines(name: str, kind: str, feedback: str, width: float) -> list[str]:
    """The name, then the kind (when the name does not say it) and the feedback wrapped into two lines."""
    chars = max(8, int((width - TEXT_PAD - 6) // CHAR_W))
    lines = [truncate(name, chars)]
    body = f"{kind}: {feedback}" if feedback and kind and kind != name else (
        feedback or (kind if kind != name else ""))
    words = body.split()
    for i in range(FEEDBACK_LINES):
        if not words:
            break
        line = ""
        while words and len(line) + bool(line) + len(words[0]) <= chars:
            line += (" " if line else "") + words.pop(0)
        if not line:  # one word longer than the line: cut it
            line, words[0] = words[0][:chars], words[0][chars:]
        if words and i == FEEDBACK_LINES - 1:
            line = truncate(line + " " + " ".join(words), chars)
        lines.append(line)
    return lines


def truncate(text: str, chars: int) -> str:
    return text if len(text) <= chars else text[:max(1, chars - 3)].rstrip() + "..."


# --- PNG ----------------------------------------------------------------------------------------------
HEADER_H = 56
MIN_PICTURE_W = 760
FONT = cv2.FONT_HERSHEY_SIMPLEX
TITLE_SCALE, TEXT_SCALE = 0.45, 0.4


def _bgr(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
    return rgb[2], rgb[1], rgb[0]


def _ascii(text: str) -> str:
    return text.encode("ascii", "replace").decode("ascii")


def _fit(text: str, scale: float, thickness: int, width: float) -> str:
    """Shorten ``text`` until OpenCV's font draws it within ``width`` pixels."""
    text = _ascii(text)
    while len(text) > 4 and cv2.getTextSize(text, FONT, scale, thickness)[0][0] > width:
        text = text[:-4].rstrip() + "..."
    return text


def render_image(layout: TreeLayout, t_s: float | None = None) -> np.ndarray:
    """The layout drawn as a BGR image: header (mission, tick, time, root), legend, edges, boxes."""
    width = int(max(layout.width, MIN_PICTURE_W))
    image = np.full((int(layout.height) + HEADER_H, width, 3), 255, np.uint8)
    header = f"{layout.mission or 'tree'}   tick {layout.tick}" + (f"   t = {t_s:.2f} s" if t_s is not None else "")
    cv2.putText(image, _fit(header, 0.6, 2, width - 380), (MARGIN, 24), FONT, 0.6, (30, 30, 30), 2, cv2.LINE_AA)
    cv2.putText(image, f"root {layout.root_status or '?'}", (MARGIN, 46), FONT,
                TEXT_SCALE, (90, 90, 90), 1, cv2.LINE_AA)
    x = width - MARGIN - 4 * 88
    for status in STATUSES:
        cv2.rectangle(image, (x, 12), (x + 14, 26), _bgr(STATUS_RGB[status]), -1)
        cv2.putText(image, status, (x + 18, 24), FONT, 0.38, (40, 40, 40), 1, cv2.LINE_AA)
        x += 88
    cv2.line(image, (0, HEADER_H - 2), (width, HEADER_H - 2), (220, 220, 220), 1)
    for e in layout.edges:
        pts = np.array([[round(px), round(py) + HEADER_H] for px, py in e.points], np.int32)
        cv2.polylines(image, [pts], False, (150, 150, 150), 1, cv2.LINE_AA)
    for b in layout.nodes:
        _draw_box(image, b, HEADER_H)
    return image


def _draw_box(image: np.ndarray, b: NodeBox, dy: int) -> None:
    status = b.status if b.status in STATUS_RGB else "INVALID"
    x0, y0, x1, y1 = round(b.x), round(b.y) + dy, round(b.x + b.w), round(b.y + b.h) + dy
    colour = _bgr(STATUS_RGB[status])
    cv2.rectangle(image, (x0, y0), (x1, y1), _bgr(STATUS_TINT_RGB[status]), -1)
    cv2.rectangle(image, (x0, y0), (x0 + 5, y1), colour, -1)
    cv2.rectangle(image, (x0, y0), (x1, y1), colour, 2)
    room = b.w - TEXT_PAD - 6
    cv2.putText(image, _fit(b.lines[0], TITLE_SCALE, 1, room), (x0 + TEXT_PAD, y0 + 18), FONT, TITLE_SCALE,
                (20, 20, 20), 1, cv2.LINE_AA)
    for i, line in enumerate(b.lines[1:]):
        cv2.putText(image, _fit(line, TEXT_SCALE, 1, room), (x0 + TEXT_PAD, y0 + 36 + 15 * i), FONT, TEXT_SCALE,
                    (70, 70, 70), 1, cv2.LINE_AA)


def write_png(layout: TreeLayout, path: str | Path, t_s: float | None = None) -> Path:
    """Draw the layout to ``path`` (OSError with the path when it cannot be written)."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise OSError(f"{path}: the picture is a PNG, name it FILE.png")
    if not cv2.imwrite(str(path), render_image(layout, t_s)):
        raise OSError(f"{path}: cannot write the PNG (does the folder exist?)")
    return path


__all__ = ["TreeLayout", "NodeBox", "Edge", "layout_tree", "render_image", "write_png", "box_lines",
           "TOP_DOWN", "LEFT_RIGHT", "STATUS_RGB"]
