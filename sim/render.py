"""RGB-D rendering of a world as the D455 would see it.

Why it is built this way (the budget is 25 ms per 640x480 frame on one core):
- every surface except cylinder sides is a planar convex polygon; OpenCV rasterises its
  near-clipped projection into a coverage mask and the depth along each pixel's ray is solved
  analytically on the face's screen rectangle only;
- a pixel ray is ``R @ (xn[col], yn[row], 1)``, so any dot product with it is a row term plus a
  column term (broadcast, no per-pixel matrix product), and the ray parameter is the z-depth;
- texture coordinates are linear along a ray too, so they are written with the depth on the
  same rectangle; colours then come from one gather into the packed texture atlas of
  :mod:`sim.textures` (mip level chosen from each pixel's footprint);
- noise comes from tables drawn once, read at a per-frame offset chosen from (seed, stamp), so the
  same seed, pose and stamp give byte-identical frames in any order.

The camera follows the RealSense optical convention (x right, y down, z forward) and is an ideal
pinhole (the stream is taken as already rectified; the intrinsics' distortion is not applied).
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import cv2
import numpy as np

from common.camera import DEPTH_MAX_M, DEPTH_MIN_M, D455_640x480, Intrinsics, RgbdFrame
from sim.textures import LEVELS, TEXELS_PER_M, TILE_TEXELS, material_levels
from sim.world import Cylinder, World

NEAR_M = 0.05  # clip plane for rasterising; depth below DEPTH_MIN_M is reported invalid anyway
LIGHT_DIR = np.array([0.35, 0.55, 0.76]) / np.linalg.norm([0.35, 0.55, 0.76])
THIN_CAP_RADIUS_M = 0.03  # cylinders thinner than this are drawn without end caps
_FAR_M = 1.0e4  # depth buffer value where no surface is hit (reads the black sentinel face)
_UV_BIAS = float(1 << 16)  # texels added so texture coordinates stay positive (clean wrap)


@dataclass(frozen=True)
class NoiseModel:
    """D455-like depth errors: sigma = k * z^2 (2 % at 4 m), dropouts, motion blur."""

    depth_sigma_k_per_m: float = 0.02 / 4.0  # sigma_m = k * z_m^2 -> 0.08 m at 4 m
    dropout_fraction: float = 0.003
    colour_noise_levels: int = 3  # +- grey levels of sensor noise
    exposure_s: float = 1.0 / 30.0  # blur length = angular rate * exposure * focal length
    blur_min_px: float = 1.5  # no blur below this streak length
    depth_noise_per_rps: float = 2.0  # extra depth sigma factor per rad/s of angular rate
    shiny_extra_depth: tuple[float, float] = (0.25, 1.2)  # reflections look this much farther
    stereo_baseline_m: float = 0.095  # D455: background just left of a near edge has no depth (0 = off)


@dataclass
class _Faces:
    """Planar convex faces as flat arrays (one row per face, corners counter-clockwise)."""

    corners: np.ndarray  # (F, 4, 3) world
    normal: np.ndarray  # (F, 3) unit, outward for one-sided faces
    axis_u: np.ndarray  # (F, 3) unit, texture u direction
    axis_v: np.ndarray  # (F, 3) unit, texture v direction
    offset_uv: np.ndarray  # (F, 2) metres added to the texture coordinates
    one_sided: np.ndarray  # (F,) bool
    disc: np.ndarray  # (F,) bool: a disc inscribed in the quad (cylinder caps)
    material: np.ndarray  # (F,) int slot in the atlas
    shiny: np.ndarray  # (F,) float invalid fraction, or -1 when not shiny
    owner: list[str]  # name of the wall, box, cylinder or patch each face belongs to


class Renderer:
    """Renders RGB-D frames of ``world`` from camera poses ``T_world_camera``.

    One renderer reuses its scratch buffers from frame to frame: use one per thread. A world that
    changes during a run is handed over with :meth:`set_world`; the noise tables, the scratch buffers
    and (while the set of materials stays the same) the texture atlas are kept.
    """

    world: World  # what is drawn ...
    t_s: float  # ... with its actors where they are at this sim time
    _faces: _Faces
    _caps: dict[int, list[tuple[int, float]]]  # cylinder index -> its end discs' (face row, z)
    _cylinders: list[dict]
    _cyl_corners: np.ndarray
    _axes32: tuple[np.ndarray, np.ndarray]  # texture axes per face (float32), as the offsets are computed
    _off: np.ndarray  # seeded texture offsets per face (m)
    _origin: np.ndarray  # where each face's texture is anchored (world frame)

    def __init__(self, world: World, intrinsics: Intrinsics = D455_640x480, seed: int = 0,
                 noise: NoiseModel | None = None, t_s: float = 0.0, threads: int = 2) -> None:
        """``t_s``: the sim time at which the world's actors are drawn (see :meth:`set_world`);
        ``threads`` 2 computes the depth image beside the colour one (the same frame either way)."""
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="render-depth") if threads > 1 else None
        self.intrinsics = intrinsics
        self.seed = int(seed)
        self.noise = noise or NoiseModel()
        h, w = intrinsics.height, intrinsics.width
        self._h, self._w = h, w
        self._xn = ((np.arange(w) - intrinsics.cx) / intrinsics.fx).astype(np.float32)
        self._yn = ((np.arange(h) - intrinsics.cy) / intrinsics.fy).astype(np.float32)
        self._materials: list[str] = []
        self._atlas = np.zeros(1, np.uint32)
        self._build(world, t_s)

        # Noise tables, read at a random offset each frame.
        rng = np.random.default_rng([self.seed, 0x5EED])
        n = h * w
        self._gauss = rng.standard_normal(2 * n).astype(np.float32)
        self._uniform = rng.random(2 * n, dtype=np.float32)
        self._colour_noise = rng.integers(0, 2 * self.noise.colour_noise_levels + 1, (2 * n * 3,),
                                          dtype=np.uint8)
        # Scratch buffers (the hot path writes into these instead of allocating).
        self._t = np.empty((h, w), np.float32)
        self._id = np.empty((h, w), np.int16)
        self._mask = np.zeros((h, w), np.uint8)
        self._cols = np.arange(w, dtype=np.float32)[None, :]
        self._u = np.zeros((h, w), np.float32)  # texture coordinates in texels (biased > 0)
        self._v = np.zeros((h, w), np.float32)

    def set_world(self, world: World, t_s: float | None = None) -> bool:
        """Draw ``world`` from the next frame on, its actors where they are at sim time ``t_s`` (None:
        the time of the last call).

        When only cylinder and actor centres differ from the current world (same objects otherwise,
        a walking person), they are moved in place; anything else rebuilds the surface tables.
        Either way the frames are the same as a new renderer's would be. Returns True on the fast path.
        """
        t_s = self.t_s if t_s is None else float(t_s)
        if not _same_layout(self.world, world):
            self._build(world, t_s)
            return False
        self.world, self.t_s = world, t_s
        centres = _cylinder_centres(world, t_s)
        moved = [k for k, c in enumerate(centres) if c != self._cylinders[k]["centre"]]
        if not moved:
            return True
        corners, origin = self._faces.corners, self._origin
        for k in moved:
            cyl = self._cylinders[k]
            cyl.update(_cylinder_entry(centres[k], cyl["radius"], cyl["z0"], cyl["z1"], cyl["anchored"]))
            self._cyl_corners[k] = _box_corners(cyl["bbox"])
            origin[self._n_faces + k] = cyl["origin"]
            for row, z in self._caps.get(k, ()):
                # A level square moved sideways keeps its normal and texture axes: only corners change.
                corners[row] = np.asarray(_cap_quad(centres[k], cyl["radius"], z), dtype=float)
                origin[row] = corners[row, 0]
        self._uv_tables()
        return True

    def _build(self, world: World, t_s: float) -> None:
        """Every surface table of ``world`` (actors placed at ``t_s``); the atlas only when the materials
        differ from the current ones."""
        materials: list[str] = []
        caps: dict[int, list[tuple[int, float]]] = {}
        round_things = _round_things(world, t_s)
        faces = _build_faces(world, materials, round_things, caps)
        cylinders = _build_cylinders(materials, round_things)
        f_total = len(faces.normal) + len(cylinders)
        if f_total >= np.iinfo(np.int16).max:
            raise ValueError(f"world '{world.name}' has {f_total} surfaces; the renderer handles "
                             f"at most {np.iinfo(np.int16).max - 1}")
        self.world, self.t_s = world, float(t_s)
        self._faces = faces
        self._caps = caps
        self._cylinders = cylinders
        self._cyl_corners = np.array([_box_corners(c["bbox"]) for c in cylinders]).reshape(-1, 8, 3)
        if materials != self._materials:
            # One texture library for every world: surfaces differ by their seeded uv offsets.
            self._atlas = np.concatenate([material_levels(m, 0).reshape(-1)
                                          for m in materials]) if materials else np.zeros(1, np.uint32)
            self._materials = materials

        # Per-face tables with one extra sentinel row at the end, read where no surface is hit.
        level_size = TILE_TEXELS * TILE_TEXELS
        mat = np.concatenate([faces.material, [c["material"] for c in cylinders], [0]])
        self._tex_base = (mat * (LEVELS * level_size)).astype(np.int32)
        self._shiny = np.concatenate([faces.shiny, -np.ones(len(cylinders) + 1)]).astype(np.float32)
        self._has_shiny = bool((self._shiny >= 0).any())
        self._sentinel = f_total  # face id of "no surface": the last row of every table
        self._inv_dist = np.zeros(f_total + 1, np.float32)
        self._n_faces = len(faces.normal)
        self._surface_names = list(faces.owner) + [c["name"] for c in cylinders]
        self._f_total = f_total
        self._shading_tables()
        self._origin = np.concatenate([faces.corners[:, 0, :], np.array(
            [c["origin"] for c in cylinders]).reshape(-1, 3), [[0, 0, 0]]])
        self._uv_tables()

    def _shading_tables(self) -> None:
        """Shade and texture axes per face: they depend on orientations only, not on where things stand."""
        faces, cylinders = self._faces, self._cylinders
        normals = np.concatenate([faces.normal, np.array([c["shade_normal"] for c in cylinders]
                                                         ).reshape(-1, 3), [[0, 0, 1]]])
        ndl = normals @ LIGHT_DIR
        two_sided = np.concatenate([~faces.one_sided, np.ones(len(cylinders), bool), [False]])
        ndl = np.where(two_sided, np.abs(ndl), np.maximum(ndl, 0.0))
        shade = 0.6 + 0.4 * ndl
        shade[-1] = 0.0
        self._shade = np.round(shade * 255).astype(np.uint8)
        au = np.concatenate([faces.axis_u, np.tile([[0.7071, 0.7071, 0.0]], (len(cylinders), 1)),
                             [[0, 0, 0]]]).astype(np.float32)
        av = np.concatenate([faces.axis_v, np.tile([[0.0, 0.0, 1.0]], (len(cylinders), 1)),
                             [[0, 0, 0]]]).astype(np.float32)
        self._axes32 = au, av
        self._off = np.concatenate([faces.offset_uv, np.array([c["offset_uv"] for c in cylinders]
                                                              ).reshape(-1, 2), [[0, 0]]])
        self._au = au.astype(np.float64) * TEXELS_PER_M
        self._av = av.astype(np.float64) * TEXELS_PER_M

    def _uv_tables(self) -> None:
        """Texture offsets per face from where each surface's texture origin (``_origin``) is now."""
        au, av = self._axes32
        off, origin = self._off, self._origin
        # u = axis_u . p + cu, in texels, kept positive so the bit-mask wrap is a plain modulo.
        self._cu = (off[:, 0] - np.einsum("ij,ij->i", au, origin)) * TEXELS_PER_M + _UV_BIAS
        self._cv = (off[:, 1] - np.einsum("ij,ij->i", av, origin)) * TEXELS_PER_M + _UV_BIAS

    # -- public ---------------------------------------------------------------------------------

    def render(self, T_world_camera: np.ndarray, angular_rate_rps: float = 0.0, stamp_ns: int = 0,
               angular_velocity_camera_rps: np.ndarray | None = None) -> RgbdFrame:
        """One RGB-D frame seen from ``T_world_camera`` (4x4, optical camera frame -> world).

        ``angular_rate_rps`` blurs the colour image along the image motion (horizontal unless
        ``angular_velocity_camera_rps`` gives the direction) and adds depth noise.
        """
        T = np.asarray(T_world_camera, dtype=np.float64)
        if T.shape != (4, 4):
            raise ValueError(f"T_world_camera must be 4x4, got shape {T.shape}")
        R = T[:3, :3]
        o = T[:3, 3]
        self._raycast(R, o)
        ids = self._id.astype(np.intp)  # sentinel, not -1, so every take is a plain index
        rng = np.random.default_rng([self.seed, int(stamp_ns) & 0xFFFFFFFFFFFFFFFF])
        offsets = rng.integers(0, self._h * self._w, 4)
        # Depth and colour only read the ray-cast buffers: depth runs on the second core meanwhile.
        depth = self._pool.submit(self._depth, ids, offsets, abs(angular_rate_rps)) if self._pool else None
        colour = self._shade_and_texture(o, ids)
        colour = self._colour_effects(colour, offsets[3], angular_rate_rps, angular_velocity_camera_rps)
        depth_mm = depth.result() if depth is not None else self._depth(ids, offsets, abs(angular_rate_rps))
        return RgbdFrame(colour=colour, depth_mm=depth_mm, intrinsics=self.intrinsics,
                         stamp_ns=int(stamp_ns), meta={"source": "sim", "world": self.world.name})

    def visible_surfaces(self, T_world_camera: np.ndarray) -> dict[str, int]:
        """Pixels each named surface (wall, box, cylinder, patch, floor) covers in the view."""
        T = np.asarray(T_world_camera, dtype=np.float64)
        self._raycast(T[:3, :3], T[:3, 3])
        counts = np.bincount(self._id.ravel().astype(np.intp), minlength=self._sentinel + 1)
        out: dict[str, int] = {}
        for face, count in enumerate(counts[:-1].tolist()):
            if count:
                name = self._surface_names[face]
                out[name] = out.get(name, 0) + count
        return out

    def true_depth_m(self, T_world_camera: np.ndarray) -> np.ndarray:
        """Noise-free z-depth in metres (inf where nothing is hit), for tests and scoring."""
        T = np.asarray(T_world_camera, dtype=np.float64)
        self._raycast(T[:3, :3], T[:3, 3])
        return np.where(self._id != self._sentinel, self._t, np.float32(np.inf))

    # -- ray casting ----------------------------------------------------------------------------

    def _raycast(self, R: np.ndarray, o: np.ndarray) -> None:
        """Fill the depth, face-id and texture-coordinate buffers for a camera at (R, o).

        A texture coordinate on a plane is linear along the ray, u = (a.o + cu) + t (a.d), with
        a.d = (a^T R) . (xn, yn, 1) a row term plus a column term, so it is computed on the
        face's screen rectangle together with the depth, without per-pixel table lookups.
        """
        t, ids = self._t, self._id
        t.fill(_FAR_M)  # finite, so texture maths on empty pixels stays finite
        ids.fill(self._sentinel)
        f = self._faces
        fx, fy = self.intrinsics.fx, self.intrinsics.fy
        cx, cy = self.intrinsics.cx, self.intrinsics.cy
        h, w = self._h, self._w
        xn, yn = self._xn, self._yn
        # Per-face numbers for this pose (Python floats keep the pixel maths in float32).
        Au = (self._au @ R).tolist()
        Av = (self._av @ R).tolist()
        cu = (self._cu + self._au @ o).tolist()
        cv = (self._cv + self._av @ o).tolist()

        corners_cam = (f.corners - o) @ R  # (F, 4, 3): world -> camera is R^T (p - o)
        num = np.einsum("ij,ij->i", f.normal, f.corners[:, 0, :] - o)  # n.(P0 - o)
        nR = (f.normal @ R).tolist()  # n . d = nR0 xn + nR1 yn + nR2
        zc = corners_cam[:, :, 2]
        visible = ~(f.one_sided & (num >= -1e-9))
        visible &= zc.max(axis=1) > NEAR_M
        visible &= np.abs(num) > 1e-6
        # Faces wholly in front of the near plane: project and bound them all at once.
        in_front = zc.min(axis=1) >= NEAR_M
        with np.errstate(divide="ignore", invalid="ignore"):
            pu = corners_cam[:, :, 0] / zc * fx + cx
            pv = corners_cam[:, :, 1] / zc * fy + cy
        off_screen = in_front & ((pu.max(axis=1) < 0) | (pu.min(axis=1) > w - 1) |
                                 (pv.max(axis=1) < 0) | (pv.min(axis=1) > h - 1))
        visible &= ~off_screen
        num = num.tolist()
        mask = self._mask
        for i in np.flatnonzero(visible).tolist():
            if in_front[i]:
                px, py = pu[i], pv[i]
            else:
                poly = _clip_near(corners_cam[i])
                if poly is None:
                    continue
                px = poly[:, 0] / poly[:, 2] * fx + cx
                py = poly[:, 1] / poly[:, 2] * fy + cy
            c0 = max(int(math.floor(px.min())), 0)
            c1 = min(int(math.ceil(px.max())) + 1, w)
            r0 = max(int(math.floor(py.min())), 0)
            r1 = min(int(math.ceil(py.max())) + 1, h)
            if c0 >= c1 or r0 >= r1:
                continue
            region = mask[r0:r1, c0:c1]
            region.fill(0)
            if f.disc[i]:
                _fill_disc(region, corners_cam[i], c0, r0, fx, fy, cx, cy)
            else:
                pts = np.round(np.stack([px - c0, py - r0], axis=1) * 16).astype(np.int32)
                cv2.fillConvexPoly(region, pts, 1, lineType=cv2.LINE_8, shift=4)
            xs, ys = xn[c0:c1], yn[r0:r1]
            a, b, c = nR[i]
            ti = (b * ys + c)[:, None] + (a * xs)[None, :]
            with np.errstate(divide="ignore", invalid="ignore"):
                np.divide(num[i], ti, out=ti)
            tr = t[r0:r1, c0:c1]
            win = ti < tr
            win &= region.view(bool)
            win &= ti > 0
            self._write(ti, win, i, r0, r1, c0, c1, xs, ys, Au[i], Av[i], cu[i], cv[i])
        if self._cylinders:
            boxes = _project_boxes(self._cyl_corners, R, o, self.intrinsics)
            for k, box in enumerate(boxes):
                if box is not None:
                    i = self._n_faces + k
                    self._cast_cylinder(self._cylinders[k], i, box, R, o, Au[i], Av[i], cu[i], cv[i])

    def _write(self, ti: np.ndarray, win: np.ndarray, face: int, r0: int, r1: int, c0: int, c1: int,
               xs: np.ndarray, ys: np.ndarray, au: list, av: list, cu: float, cv: float) -> None:
        """Store depth, face id and texture coordinates where a surface is the nearest so far."""
        count = int(np.count_nonzero(win))
        if count == 0:
            return
        if count * 4 < win.size:
            # Few winners in a large rectangle (a thin leg, a hidden face): work on them only.
            rr, cc = np.nonzero(win)
            tw = ti[rr, cc]
            rows, cols = rr + r0, cc + c0
            self._t[rows, cols] = tw
            self._id[rows, cols] = face
            xw, yw = xs[cc], ys[rr]
            self._u[rows, cols] = (au[0] * xw + au[1] * yw + au[2]) * tw + cu
            self._v[rows, cols] = (av[0] * xw + av[1] * yw + av[2]) * tw + cv
            return
        np.copyto(self._t[r0:r1, c0:c1], ti, where=win)
        np.copyto(self._id[r0:r1, c0:c1], np.int16(face), where=win)
        for coeff, const, buf in ((au, cu, self._u), (av, cv, self._v)):
            uv = (coeff[1] * ys + coeff[2])[:, None] + (coeff[0] * xs)[None, :]
            uv *= ti
            uv += const
            np.copyto(buf[r0:r1, c0:c1], uv, where=win)

    def _cast_cylinder(self, cyl: dict, face_id: int, box: tuple[int, int, int, int], R: np.ndarray,
                       o: np.ndarray, au: list, av: list, cu: float, cv: float) -> None:
        """Side of a vertical cylinder: |(o + t d)_xy - c|^2 = r^2 on its screen rectangle."""
        ox, oy = float(o[0] - cyl["centre"][0]), float(o[1] - cyl["centre"][1])
        qc = ox * ox + oy * oy - cyl["radius"] ** 2
        if qc <= 0.0:
            return  # camera inside the cylinder: nothing sensible to draw
        r0, r1, c0, c1 = box
        xs, ys = self._xn[c0:c1], self._yn[r0:r1]
        xn, yn = xs[None, :], ys[:, None]
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
        dx = r00 * xn + (r01 * yn + r02)
        dy = r10 * xn + (r11 * yn + r12)
        qa = dx * dx + dy * dy
        qb = 2.0 * (ox * dx + oy * dy)
        disc = qb * qb - 4.0 * qa * qc
        with np.errstate(invalid="ignore", divide="ignore"):
            ti = (-qb - np.sqrt(disc)) / (2.0 * qa)
        z = float(o[2]) + ti * (r20 * xn + (r21 * yn + r22))
        tr = self._t[r0:r1, c0:c1]
        win = (disc >= 0) & (ti > NEAR_M) & (z >= cyl["z0"]) & (z <= cyl["z1"]) & (ti < tr)
        self._write(ti, win, face_id, r0, r1, c0, c1, xs, ys, au, av, cu, cv)

    # -- shading --------------------------------------------------------------------------------

    def _shade_and_texture(self, o: np.ndarray, ids: np.ndarray) -> np.ndarray:
        """Colour from the depth, face-id and texture-coordinate buffers: one gather per pixel."""
        t = self._t
        # Mip level from the texel footprint of a pixel: t / fx on a facing surface, t^2 / d
        # on a plane at distance d seen at a grazing angle (the floor far ahead).
        dist = np.abs(np.einsum("ij,ij->i", self._faces.normal, self._faces.corners[:, 0, :] - o))
        inv = self._inv_dist
        inv[:self._n_faces] = TEXELS_PER_M / self.intrinsics.fx / np.maximum(dist, 1e-3)
        footprint = np.take(inv, ids)
        footprint *= t
        np.maximum(footprint, np.float32(TEXELS_PER_M / self.intrinsics.fx), out=footprint)
        footprint *= t
        mask = TILE_TEXELS - 1
        iu = self._u.astype(np.int32)
        iu &= mask
        idx = self._v.astype(np.int32)
        idx &= mask
        idx *= TILE_TEXELS
        idx += iu
        idx += np.take(self._tex_base, ids)
        level_size = np.int32(TILE_TEXELS * TILE_TEXELS)
        for threshold in (1.5, 3.0, 6.0):
            idx += (footprint > threshold).view(np.uint8) * level_size
        rgba = np.take(self._atlas, idx).view(np.uint8).reshape(self._h, self._w, 4)
        rgb = cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)
        shade = cv2.cvtColor(np.take(self._shade, ids), cv2.COLOR_GRAY2RGB)
        return cv2.multiply(rgb, shade, scale=1.0 / 255.0)

    # -- sensor effects -------------------------------------------------------------------------

    def _depth(self, ids: np.ndarray, offsets: np.ndarray, rate_rps: float) -> np.ndarray:
        t = self._t
        n = self._h * self._w
        nm = self.noise
        g = self._gauss[offsets[0]:offsets[0] + n].reshape(self._h, self._w)
        u = self._uniform[offsets[1]:offsets[1] + n].reshape(self._h, self._w)
        k = float(nm.depth_sigma_k_per_m * (1.0 + nm.depth_noise_per_rps * rate_rps))
        z = t * t
        z *= g
        z *= k
        z += t
        valid = u >= nm.dropout_fraction
        valid &= t <= DEPTH_MAX_M  # beyond range (or nothing hit): no measurement, not noise
        valid &= z >= DEPTH_MIN_M
        valid &= z <= DEPTH_MAX_M
        if nm.stereo_baseline_m > 0:
            valid &= ~self._stereo_shadow(t, nm.stereo_baseline_m)
        if self._has_shiny:
            shiny = np.take(self._shiny, ids)
            is_shiny = shiny >= 0
            if is_shiny.any():
                lo, hi = nm.shiny_extra_depth
                u2 = self._uniform[offsets[2]:offsets[2] + n].reshape(self._h, self._w)
                # Reflections: depth of what the mirror shows, farther than the surface.
                np.copyto(z, t * (1.0 + lo + (hi - lo) * u2), where=is_shiny)
                valid &= ~(is_shiny & (u2 < shiny))
                valid &= z <= DEPTH_MAX_M
        z *= 1000.0
        z += 0.5
        depth = np.zeros((self._h, self._w), np.uint16)
        np.copyto(depth, z, where=valid, casting="unsafe")
        return depth

    def _stereo_shadow(self, t: np.ndarray, baseline_m: float) -> np.ndarray:
        """Pixels the right imager cannot see: depth is measured from the left imager, and a
        surface just left of a nearer object's left edge is hidden from the right one.

        A pixel at column x and depth z appears at x - fx B / z in the right image; it is hidden
        when some pixel to its right lands at or left of that position.
        """
        shift = (self.intrinsics.fx * baseline_m) / t
        right_x = self._cols - shift
        # Smallest right-image position of everything strictly to the right of each pixel.
        suffix_min = np.minimum.accumulate(right_x[:, ::-1], axis=1)[:, ::-1]
        hidden = np.zeros(t.shape, bool)
        np.less(suffix_min[:, 1:], right_x[:, :-1] - 0.5, out=hidden[:, :-1])
        return hidden

    def _colour_effects(self, rgb: np.ndarray, offset: int, rate_rps: float,
                        omega_cam: np.ndarray | None) -> np.ndarray:
        nm = self.noise
        length_px = abs(rate_rps) * nm.exposure_s * self.intrinsics.fx
        if length_px >= nm.blur_min_px:
            if omega_cam is not None and np.linalg.norm(omega_cam[:2]) > 1e-9:
                # Rotation about camera y moves the image along x; about x, along y.
                direction = np.array([omega_cam[1], -omega_cam[0]], dtype=float)
                direction /= np.linalg.norm(direction)
            else:
                direction = np.array([1.0, 0.0])
            rgb = cv2.filter2D(rgb, -1, _line_kernel(length_px, direction))
        n = self._h * self._w * 3
        start = int(offset) * 3
        rgb = cv2.add(rgb, self._colour_noise[start:start + n].reshape(self._h, self._w, 3))
        return cv2.subtract(rgb, np.full(3, nm.colour_noise_levels, np.float64))


def _line_kernel(length_px: float, direction: np.ndarray) -> np.ndarray:
    """Normalised streak of ``length_px`` pixels along ``direction`` for motion blur."""
    size = int(math.ceil(length_px)) | 1
    k = np.zeros((size, size), np.float32)
    c = size // 2
    half = length_px / 2.0
    p0 = (int(round(c - direction[0] * half)), int(round(c - direction[1] * half)))
    p1 = (int(round(c + direction[0] * half)), int(round(c + direction[1] * half)))
    cv2.line(k, p0, p1, 1.0, 1)
    return k / k.sum()


def _clip_near(corners_cam: np.ndarray) -> np.ndarray | None:
    """Clip a convex polygon (camera frame) to z >= NEAR_M (Sutherland-Hodgman, one plane)."""
    z = corners_cam[:, 2]
    if (z >= NEAR_M).all():
        return corners_cam
    out = []
    n = len(corners_cam)
    for j in range(n):
        a, b = corners_cam[j], corners_cam[(j + 1) % n]
        za, zb = a[2], b[2]
        if za >= NEAR_M:
            out.append(a)
        if (za >= NEAR_M) != (zb >= NEAR_M):
            s = (NEAR_M - za) / (zb - za)
            out.append(a + s * (b - a))
    if len(out) < 3:
        return None
    return np.array(out)


def _fill_disc(region: np.ndarray, quad_cam: np.ndarray, c0: int, r0: int, fx: float, fy: float,
               cx: float, cy: float) -> None:
    """Rasterise the disc inscribed in a square quad (camera frame) as a polygon of 24 sides."""
    centre = quad_cam.mean(axis=0)
    e1 = (quad_cam[1] - quad_cam[0]) / 2.0
    e2 = (quad_cam[3] - quad_cam[0]) / 2.0
    ang = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    pts = centre + np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2
    poly = _clip_near(pts)
    if poly is None:
        return
    px = poly[:, 0] / poly[:, 2] * fx + cx - c0
    py = poly[:, 1] / poly[:, 2] * fy + cy - r0
    cv2.fillConvexPoly(region, np.round(np.stack([px, py], 1) * 16).astype(np.int32), 1,
                       lineType=cv2.LINE_8, shift=4)


def _box_corners(bbox: np.ndarray) -> np.ndarray:
    """(8, 3) corners of an axis-aligned box given as [[min xyz], [max xyz]]; corner i's bits
    say which coordinates take the max (bit 0: x, bit 1: y, bit 2: z)."""
    lo, hi = bbox
    return np.array([[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]]
                     for i in range(8)])


def _project_boxes(corners: np.ndarray, R: np.ndarray, o: np.ndarray,
                   intr: Intrinsics) -> list[tuple[int, int, int, int] | None]:
    """Screen rectangles (r0, r1, c0, c1) covering boxes given by (K, 8, 3) corners, or None."""
    cam = (corners - o) @ R
    z = cam[..., 2]
    out: list[tuple[int, int, int, int] | None] = []
    with np.errstate(divide="ignore", invalid="ignore"):
        pu = cam[..., 0] / z * intr.fx + intr.cx
        pv = cam[..., 1] / z * intr.fy + intr.cy
    zmin, zmax = z.min(axis=1), z.max(axis=1)
    for k in range(len(corners)):
        if zmax[k] <= NEAR_M:
            out.append(None)
            continue
        if zmin[k] > NEAR_M:
            px, py = pu[k], pv[k]
        else:
            # Part of the box is behind the camera: clip its 12 edges to the near plane.
            c = cam[k]
            pts = [c[z[k] > NEAR_M]]
            for i in range(8):
                for j in (1, 2, 4):
                    if i & j:
                        continue
                    a, b = c[i], c[i | j]
                    if (a[2] > NEAR_M) != (b[2] > NEAR_M):
                        s = (NEAR_M - a[2]) / (b[2] - a[2])
                        pts.append((a + s * (b - a))[None, :])
            p = np.concatenate(pts)
            px = p[:, 0] / p[:, 2] * intr.fx + intr.cx
            py = p[:, 1] / p[:, 2] * intr.fy + intr.cy
        c0 = max(int(math.floor(px.min())), 0)
        c1 = min(int(math.ceil(px.max())) + 1, intr.width)
        r0 = max(int(math.floor(py.min())), 0)
        r1 = min(int(math.ceil(py.max())) + 1, intr.height)
        out.append((r0, r1, c0, c1) if c0 < c1 and r0 < r1 else None)
    return out


# --- world -> faces ---------------------------------------------------------------------------


def _material_slot(materials: list[str], name: str) -> int:
    if name not in materials:
        materials.append(name)
    return materials.index(name)


def _uv_offset(seed: int, index: int) -> tuple[float, float]:
    rng = np.random.default_rng([seed, index])
    return tuple(rng.uniform(0.0, TILE_TEXELS / TEXELS_PER_M, 2))


def _same_layout(a: World, b: World) -> bool:
    """The same surfaces apart from where cylinders and actors stand: what set_world moves in place."""
    if a is b:
        return True
    return (a.size_xy_m == b.size_xy_m and a.ceiling_height_m == b.ceiling_height_m and a.seed == b.seed
            and a.walls == b.walls and a.boxes == b.boxes and a.shiny == b.shiny
            and [(c.name, c.radius_m, c.height_m, c.z_min_m, c.texture, c.texture_seed) for c in a.cylinders]
            == [(c.name, c.radius_m, c.height_m, c.z_min_m, c.texture, c.texture_seed) for c in b.cylinders]
            and [(p.name, p.radius_m, p.height_m, p.texture) for p in a.actors]
            == [(p.name, p.radius_m, p.height_m, p.texture) for p in b.actors])


def _cylinder_centres(world: World, t_s: float) -> list[tuple[float, float]]:
    """Centres of the world's cylinders, then of its actors at sim time ``t_s``."""
    return [c.centre_xy for c in world.cylinders] + [a.position(t_s) for a in world.actors]


def _round_things(world: World, t_s: float) -> list[tuple[Cylinder, bool]]:
    """Every vertical cylinder to draw: the world's, then its actors' bodies (True: an actor, whose
    texture moves with it)."""
    return [(c, False) for c in world.cylinders] + [(a.body(t_s), True) for a in world.actors]


def _cap_quad(cxy: tuple[float, float], r: float, z: float) -> list[list[float]]:
    """The square a cylinder's end disc is inscribed in, counter-clockwise seen from above."""
    return [[cxy[0] - r, cxy[1] - r, z], [cxy[0] + r, cxy[1] - r, z],
            [cxy[0] + r, cxy[1] + r, z], [cxy[0] - r, cxy[1] + r, z]]


def _face_frame(corners: np.ndarray, outward=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit normal (turned to ``outward`` when given) and texture axes of a planar quad."""
    eu = corners[1] - corners[0]
    ev = corners[3] - corners[0]
    n = np.cross(eu, ev)
    n /= np.linalg.norm(n)
    if outward is not None and np.dot(n, outward) < 0:
        n = -n
    return n, eu / np.linalg.norm(eu), ev / np.linalg.norm(ev)


def _build_faces(world: World, materials: list[str], round_things: list[tuple[Cylinder, bool]],
                 caps: dict[int, list[tuple[int, float]]]) -> _Faces:
    """Every planar face; ``caps`` gets, per index into ``round_things``, its end discs' (row, z)."""
    rows: list[dict] = []

    def add(corners, texture: str, seed: int, index: int, one_sided: bool, outward=None,
            disc: bool = False, shiny: float = -1.0, owner: str = "") -> None:
        corners = np.asarray(corners, dtype=float)
        n, axis_u, axis_v = _face_frame(corners, outward)
        rows.append(dict(corners=corners, normal=n, axis_u=axis_u, axis_v=axis_v, offset_uv=_uv_offset(seed, index),
                         one_sided=one_sided, disc=disc, material=_material_slot(materials, texture),
                         shiny=shiny, owner=owner))

    sx, sy = world.size_xy_m
    m = 2.0
    floor = [[-m, -m, 0], [sx + m, -m, 0], [sx + m, sy + m, 0], [-m, sy + m, 0]]
    add(floor, "floor", world.seed, 1, True, outward=[0, 0, 1], owner="floor")
    hc = world.ceiling_height_m
    ceiling = [[-m, -m, hc], [sx + m, -m, hc], [sx + m, sy + m, hc], [-m, sy + m, hc]]
    add(ceiling, "ceiling", world.seed, 2, True, outward=[0, 0, -1], owner="ceiling")

    for wall in world.walls:
        for k, (a, b) in enumerate(zip(wall.points_xy[:-1], wall.points_xy[1:], strict=True)):
            if np.allclose(a, b):
                continue
            h = wall.height_m
            add([[a[0], a[1], 0], [b[0], b[1], 0], [b[0], b[1], h], [a[0], a[1], h]],
                wall.texture, wall.texture_seed, k, False, owner=wall.name)

    for box in world.boxes:
        c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
        hx, hy = box.size_xy[0] / 2, box.size_xy[1] / 2
        local = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
        xy = [(box.centre_xy[0] + c * lx - s * ly, box.centre_xy[1] + s * lx + c * ly)
              for lx, ly in local]
        z0, z1 = box.z_min_m, box.z_max_m
        centre = np.array([box.centre_xy[0], box.centre_xy[1], (z0 + z1) / 2])
        for k in range(4):
            a, b = xy[k], xy[(k + 1) % 4]
            quad = [[a[0], a[1], z0], [b[0], b[1], z0], [b[0], b[1], z1], [a[0], a[1], z1]]
            add(quad, box.texture, box.texture_seed, k, True,
                outward=np.mean(quad, axis=0) - centre, owner=box.name)
        top = [[p[0], p[1], z1] for p in xy]
        add(top, box.texture, box.texture_seed, 4, True, outward=[0, 0, 1], owner=box.name)
        if z0 > 1e-6:
            add([[p[0], p[1], z0] for p in xy], box.texture, box.texture_seed, 5, True,
                outward=[0, 0, -1], owner=box.name)

    for j, (cyl, _) in enumerate(round_things):
        cxy, r = cyl.centre_xy, cyl.radius_m
        if r < THIN_CAP_RADIUS_M:
            continue  # a leg's end is a few pixels at most, and under a seat or a table top
        for z, up, k in ((cyl.z_max_m, 1, 0), (cyl.z_min_m, -1, 1)):
            if up < 0 and z <= 1e-6:
                continue
            caps.setdefault(j, []).append((len(rows), z))
            add(_cap_quad(cxy, r, z), cyl.texture, cyl.texture_seed, 10 + k, True, outward=[0, 0, up], disc=True,
                owner=cyl.name)

    for k, patch in enumerate(world.shiny):
        p0 = np.array(patch.p0_xy)
        p1 = np.array(patch.p1_xy)
        along = (p1 - p0) / np.linalg.norm(p1 - p0)
        left = np.array([-along[1], along[0]]) * 0.004  # just in front of the wall it sits on
        a, b = p0 + left, p1 + left
        quad = [[a[0], a[1], patch.z_min_m], [b[0], b[1], patch.z_min_m],
                [b[0], b[1], patch.z_max_m], [a[0], a[1], patch.z_max_m]]
        add(quad, "whiteboard", world.seed, 100 + k, True,
            outward=[left[0], left[1], 0.0], shiny=patch.invalid_fraction, owner=patch.name)

    def stack(key, dtype=float):
        return np.array([r[key] for r in rows], dtype=dtype)

    return _Faces(corners=stack("corners"), normal=stack("normal"), axis_u=stack("axis_u"),
                  axis_v=stack("axis_v"), offset_uv=stack("offset_uv"),
                  one_sided=stack("one_sided", bool), disc=stack("disc", bool),
                  material=stack("material", np.int64), shiny=stack("shiny"),
                  owner=[r["owner"] for r in rows])


def _build_cylinders(materials: list[str], round_things: list[tuple[Cylinder, bool]]) -> list[dict]:
    """The sides of the vertical cylinders, drawn by :meth:`Renderer._cast_cylinder`."""
    out = []
    for k, (cyl, anchored) in enumerate(round_things):
        # A world cylinder's texture is fixed in the room; an actor's travels with it, whatever its index.
        out.append(dict(
            name=cyl.name, radius=cyl.radius_m, z0=cyl.z_min_m, z1=cyl.z_max_m, anchored=anchored,
            **_cylinder_entry(cyl.centre_xy, cyl.radius_m, cyl.z_min_m, cyl.z_max_m, anchored),
            material=_material_slot(materials, cyl.texture), shade_normal=[0.0, -1.0, 0.0],
            offset_uv=_uv_offset(cyl.texture_seed, 20 if anchored else 20 + k)))
    return out


def _cylinder_entry(cxy: tuple[float, float], r: float, z0: float, z1: float, anchored: bool) -> dict:
    """The parts of a cylinder's entry that depend on where it stands."""
    return dict(centre=cxy, bbox=np.array([[cxy[0] - r, cxy[1] - r, z0], [cxy[0] + r, cxy[1] + r, z1]]),
                origin=[cxy[0], cxy[1], 0.0] if anchored else [0.0, 0.0, 0.0])
