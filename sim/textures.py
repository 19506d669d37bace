"""Procedural surface textures for the renderer, as precomputed lookup tables.

Each material is a seeded square tile (1 texel = 1 cm, repeating every ``TILE_TEXELS`` cm) drawn
with OpenCV primitives: patches, edges and specks of different sizes, so that ORB (FAST corners
at several scales) finds features at the distances the robot sees them. Each tile is stored at
``LEVELS`` blur levels of the same size (a mip chain without downsampling, so one index formula
serves every level) and packed as RGBA uint32, so the renderer colours a frame with one gather.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

TILE_TEXELS = 512  # power of two: texel indices wrap with a bit mask
TEXELS_PER_M = 100.0
LEVELS = 4  # footprint of 1, 2, 4, 8 texels per pixel


def _noise(rng: np.random.Generator, size: int, cells: int, amplitude: float) -> np.ndarray:
    """Smooth value noise, mostly brightness: a coarse random grid resized up (cubic)."""
    coarse = rng.uniform(-amplitude, amplitude, (cells, cells, 1)) + rng.uniform(
        -amplitude / 5, amplitude / 5, (cells, cells, 3))
    coarse = coarse.astype(np.float32)
    return cv2.resize(coarse, (size, size), interpolation=cv2.INTER_CUBIC)


def _shapes(img: np.ndarray, rng: np.random.Generator, count: int, size_range: tuple[int, int],
            palette: np.ndarray, kinds: str = "rcl") -> None:
    """Draw ``count`` random filled rectangles, circles and line strokes in place."""
    n = img.shape[0]
    for _ in range(count):
        kind = kinds[int(rng.integers(len(kinds)))]
        colour = tuple(int(c) for c in palette[int(rng.integers(len(palette)))])
        x, y = (int(v) for v in rng.integers(0, n, 2))
        s = int(rng.integers(size_range[0], size_range[1] + 1))
        if kind == "r":
            w, h = s, int(rng.integers(max(2, s // 3), s * 2 + 1))
            cv2.rectangle(img, (x, y), (x + w, y + h), colour, -1)
        elif kind == "c":
            cv2.circle(img, (x, y), max(1, s // 2), colour, -1, lineType=cv2.LINE_8)
        else:
            angle = rng.uniform(0, np.pi)
            dx, dy = int(np.cos(angle) * s), int(np.sin(angle) * s)
            cv2.line(img, (x, y), (x + dx, y + dy), colour, int(rng.integers(1, 4)))


def _palette(rng: np.random.Generator, base: tuple[int, int, int], spread: int, count: int,
             hue: float = 0.3) -> np.ndarray:
    """Colours around ``base``: mostly lighter and darker, with a little hue (1.0 = any hue)."""
    light = rng.integers(-spread, spread + 1, (count, 1))
    tint = rng.integers(-int(spread * hue), int(spread * hue) + 1, (count, 3))
    return np.clip(np.array(base) + light + tint, 0, 255)


def _draw_material(material: str, rng: np.random.Generator) -> np.ndarray:
    n = TILE_TEXELS
    bases = {
        "floor": (150, 130, 110), "paint": (200, 196, 185), "poster": (180, 170, 160),
        "wood": (160, 115, 70), "cabinet": (120, 125, 135), "metal": (150, 152, 158),
        "whiteboard": (238, 238, 235), "concrete": (135, 135, 130), "ceiling": (215, 215, 210),
        "fabric": (70, 80, 120),
    }
    base = np.array(bases[material], dtype=np.float32)
    img = np.empty((n, n, 3), dtype=np.float32)
    img[:] = base
    img += _noise(rng, n, 8, 25.0) + _noise(rng, n, 40, 12.0)
    img = np.clip(img, 0, 255).astype(np.uint8)

    if material == "floor":
        tile = 32  # 32 cm tiles with grout, each tile slightly different
        shade = rng.integers(-25, 26, (n // tile, n // tile, 1))
        img = np.clip(img.astype(np.int16) + np.kron(shade, np.ones((tile, tile, 1), np.int16)),
                      0, 255).astype(np.uint8)
        _shapes(img, rng, 2500, (2, 7), _palette(rng, (90, 75, 60), 60, 12), "rc")
        img[::tile, :] = (70, 60, 50)
        img[:, ::tile] = (70, 60, 50)
    elif material in ("paint", "concrete"):
        _shapes(img, rng, 900, (6, 40), _palette(rng, bases[material], 90, 16))
        _shapes(img, rng, 1500, (2, 6), _palette(rng, (60, 60, 60), 50, 8), "rc")
    elif material == "poster":
        _shapes(img, rng, 2000, (4, 30), _palette(rng, (128, 128, 128), 110, 24, hue=0.8))
    elif material == "wood":
        rows = np.arange(n, dtype=np.float32)[:, None]
        grain = 18.0 * np.sin(rows * 0.35 + 3.0 * np.sin(np.arange(n)[None, :] * 0.02))
        img = np.clip(img.astype(np.float32) + grain[..., None], 0, 255).astype(np.uint8)
        _shapes(img, rng, 1400, (3, 20), _palette(rng, (110, 70, 40), 60, 12))
    elif material == "cabinet":
        _shapes(img, rng, 1200, (4, 30), _palette(rng, (120, 125, 135), 80, 12))
        for p in range(0, n, 64):
            cv2.rectangle(img, (p + 4, 4), (p + 60, n - 4), (60, 60, 70), 2)
            cv2.rectangle(img, (p + 28, 200), (p + 36, 240), (30, 30, 30), -1)
    elif material == "metal":
        _shapes(img, rng, 1800, (2, 14), _palette(rng, (150, 152, 158), 90, 10), "lrc")
    elif material == "whiteboard":
        _shapes(img, rng, 120, (10, 60), np.array([[30, 30, 160], [30, 120, 40], [20, 20, 20],
                                                   [170, 30, 30]]), "l")
    elif material == "ceiling":
        for p in range(0, n, 60):
            img[p:p + 2, :] = (150, 150, 150)
            img[:, p:p + 2] = (150, 150, 150)
        _shapes(img, rng, 900, (2, 8), _palette(rng, (170, 170, 170), 50, 6), "rc")
    elif material == "fabric":
        _shapes(img, rng, 2500, (2, 10), _palette(rng, (70, 80, 120), 70, 12))
    else:  # pragma: no cover - world validation only lets known materials through
        raise KeyError(f"unknown material '{material}'")
    return img


@lru_cache(maxsize=64)
def material_levels(material: str, seed: int) -> np.ndarray:
    """(LEVELS, N, N) uint32 RGBA texels of one material, blurred more at every level."""
    rng = np.random.default_rng([seed, sum(ord(c) * 31 ** i for i, c in enumerate(material))])
    rgb = _draw_material(material, rng)
    levels = np.empty((LEVELS, TILE_TEXELS, TILE_TEXELS), dtype=np.uint32)
    for level in range(LEVELS):
        if level == 0:
            img = rgb
        else:
            sigma = 0.5 * 2 ** level
            pad = int(4 * sigma) + 1  # pad by wrapping so the blurred tile still repeats seamlessly
            wrapped = np.pad(rgb, ((pad, pad), (pad, pad), (0, 0)), mode="wrap")
            img = cv2.GaussianBlur(wrapped, (0, 0), sigma)[pad:-pad, pad:-pad]
        rgba = np.dstack([img, np.full(img.shape[:2], 255, np.uint8)])
        levels[level] = np.ascontiguousarray(rgba).view(np.uint32)[..., 0]
    levels.setflags(write=False)
    return levels
