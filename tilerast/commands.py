"""The CommandList: what to draw, in world space, with nothing SVG left in it.

Input: calls of `CommandListBuilder` (from a frontend). Output: a frozen `CommandList`,
read by `tilerast.setup`.

Contract:
- `points` (P, 2) float64 world coordinates; `triangles` (T, 3) int32, `segments` (S, 2)
  int32 and `edges` (E, 2) int32 index into it. World space is the drawing's canvas at
  scale 1; the viewport maps it to the screen.
- `draws` is the draw order. Each record is one of
  FILL        triangles[first:first+count], covered per sample by `rule`:
              NONZERO / EVENODD count each triangle +-1 by its orientation (a signed fan),
              UNION counts any cover (clipped strokes: overlaps paint once).
  PATH        edges[first:first+count], the directed edges of closed contours, covered per
              sample by `rule` (NONZERO / EVENODD) on the contours' winding numbers: the
              same coverage as the FILL of their signed fan, found by sparse scanlines
              (tilerast.raster_path) instead of per triangle.
  HAIRLINE    segments[first:first+count], lines one pixel thick, box-filtered per pixel
              (Bresenham's one-pixel line when ALIASED), painted with the paint's alpha
              times `alpha` (the stroke's width in device pixels: a thin stroke keeps its
              weight).
  POINT       points[first:first+count], each filling the whole screen pixel it falls in.
  PUSH_LAYER  opens a transparent layer; `first` is the index of its POP_LAYER.
  POP_LAYER   composites the layer onto the one below with opacity `alpha`, by the
              `Composite` in `rule` (the PUSH_LAYER's `rule` says it too): NORMAL
              (source-over) or a blend mode; CLIP and LUMINANCE make the layer a mask
              instead, which multiplies the layer below it per sample by its alpha (CLIP)
              or its luminance (LUMINANCE) and draws nothing itself. Mask layers come last
              in the layer they mask (after all its other draws; setup refuses others). A
              mask layer is kept even when nothing was drawn in it (an empty mask hides
              all), and it covers the box of the layer it masks (tilerast.mask_bins).
- `flags & ALIASED`: coverage is taken once at the pixel centre (shape-rendering crispEdges);
  a hairline is Bresenham's line.
- `paints[paint]`: SOLID colour (straight sRGB, alpha includes every opacity) or IMAGE
  (`images[image]`, (h, w, 4) uint8 straight sRGB, placed by `image_to_world`, which maps
  texel coordinates (0..w, 0..h) to world space; its `filter` an `ImageFilter`, plus
  IMAGE_REPEAT when the image repeats over the plane, a pattern tile), or a gradient, LINEAR or RADIAL:
  `images[image]` is its (1, RAMP_SIZE, 4) colour ramp (tilerast.gradient), `image_to_world`
  maps the gradient's unit space to world space, `radial` = (cx, cy, r0) are the circles
  there (start at the origin with radius r0, end at (cx, cy) with radius 1; zeros for
  LINEAR, where t = x), `spread` a `Spread`; `color[3]` is the opacity on top of the ramp.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from itertools import chain

import numpy as np

from .affine import Affine


class Op(IntEnum):
    FILL = 0
    HAIRLINE = 1
    POINT = 2
    PUSH_LAYER = 3
    POP_LAYER = 4
    PATH = 5


class Rule(IntEnum):
    NONZERO = 0
    EVENODD = 1
    UNION = 2


class Composite(IntEnum):
    """How a POP_LAYER composites (commands' contract above); NORMAL..LUMINOSITY are the
    16 blend modes of CSS compositing, in its order."""
    NORMAL = 0
    MULTIPLY = 1
    SCREEN = 2
    OVERLAY = 3
    DARKEN = 4
    LIGHTEN = 5
    COLOR_DODGE = 6
    COLOR_BURN = 7
    HARD_LIGHT = 8
    SOFT_LIGHT = 9
    DIFFERENCE = 10
    EXCLUSION = 11
    HUE = 12
    SATURATION = 13
    COLOR = 14
    LUMINOSITY = 15
    CLIP = 16
    LUMINANCE = 17


class PaintKind(IntEnum):
    SOLID = 0
    IMAGE = 1
    LINEAR = 2
    RADIAL = 3


class Spread(IntEnum):
    """What a gradient paints beyond t in 0..1 (SVG's spreadMethod)."""
    PAD = 0
    REFLECT = 1
    REPEAT = 2


class ImageFilter(IntEnum):
    NEAREST = 0
    BILINEAR = 1
    TRILINEAR = 2


# Added to an IMAGE paint's filter: texel lookups wrap around instead of clamping (pattern
# tiles), on level 0; TRILINEAR then means bicubic (tilerast.texture.REPEAT is this bit).
IMAGE_REPEAT = 4

ALIASED = 1
# PATH edges a run handed to on_paths holds at least: about 5 ms of setup and binning (at
# about 50 ns an edge), small beside a thread hand-over, and f_tigerlike's 2.8 M edges at
# 4096^2 come in 28 runs, so the last run's work after the list is built is short.
PATH_CHUNK = 100_000
# Indices into the points are int32
MAX_POINTS = 2**31 - 1

DRAW_DTYPE = np.dtype([
    ("op", np.uint8), ("rule", np.uint8), ("flags", np.uint8),
    ("first", np.int32), ("count", np.int32), ("paint", np.int32), ("alpha", np.float32),
])

PAINT_DTYPE = np.dtype([
    ("kind", np.uint8), ("filter", np.uint8), ("color", np.float32, 4),
    ("image", np.int32), ("image_to_world", np.float64, 6),
    ("spread", np.uint8), ("radial", np.float64, 3),
])


def _records(rows: list, dtype: np.dtype) -> np.ndarray:
    """np.array(rows, dtype) for a list of tuples in the fields' order, built field by field:
    numpy converts a structured record a field at a time, 1.5-2 us a record (10,000 draws and
    paints: 37 ms), a column of numbers at tens of ns a value (20 ms)."""
    out = np.empty(len(rows), dtype)
    for name, column in zip(dtype.names, zip(*rows)):
        base, shape = dtype[name].subdtype or (dtype[name], ())
        if shape:
            values = np.fromiter(chain.from_iterable(column), base, len(column) * shape[0])
            out[name] = values.reshape(len(column), *shape)
        else:
            out[name] = np.fromiter(column, base, len(column))
    return out


def _paint_records(rows: list) -> np.ndarray:
    """The paints' array from the builder's rows: a SOLID paint's row is its colour, a
    4-tuple (the rest of its record is constant), any other paint's a record's 7-tuple.
    10,000 SOLID records took 23 ms through _records, their colours alone take 4."""
    out = np.zeros(len(rows), PAINT_DTYPE)
    solid = np.fromiter(map(len, rows), np.int64, len(rows)) == 4
    out["kind"][solid] = PaintKind.SOLID
    out["image"][solid] = -1
    out["image_to_world"][solid] = (1, 0, 0, 1, 0, 0)
    colours = [r for r in rows if len(r) == 4]
    out["color"][solid] = np.fromiter(chain.from_iterable(colours), np.float32,
                                      4 * len(colours)).reshape(-1, 4)
    if not solid.all():
        out[~solid] = _records([r for r in rows if len(r) != 4], PAINT_DTYPE)
    return out


@dataclass(frozen=True)
class CommandList:
    points: np.ndarray
    triangles: np.ndarray
    segments: np.ndarray
    draws: np.ndarray
    paints: np.ndarray
    images: list = field(default_factory=list)
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int32))


class _IndexRows:
    """Rows of point indices (triangles, segments or edges) as a builder appends them."""

    def __init__(self, width: int) -> None:
        self.width = width
        self.parts: list[np.ndarray] = []
        self.count = 0

    def append(self, rows: np.ndarray) -> None:
        self.parts.append(rows.astype(np.int32, copy=False))
        self.count += len(rows)

    def array(self) -> np.ndarray:
        return (np.concatenate(self.parts) if self.parts
                else np.zeros((0, self.width), np.int32))


class CommandListBuilder:
    """Appends draws in order; `build()` concatenates everything once.

    `on_paths`, if given, is handed the draws as they are appended, in runs of at least
    PATH_CHUNK PATH edges (and the rest at build()), so that their setup can start before
    the list is complete (tilerast.path_stream): on_paths(first_draw, draws, points,
    first_point, edges), the draws as (op, rule, flags, first, count, paint, alpha)
    tuples, their points (the list's from `first_point` on) and their PATH edges (indices
    into the whole list's points)."""

    def __init__(self, on_paths=None) -> None:
        self._points: list[np.ndarray] = []
        # FILL triangles, HAIRLINE segments and PATH edges, each draw's a run of rows
        self._rows = {Op.FILL: _IndexRows(3), Op.HAIRLINE: _IndexRows(2), Op.PATH: _IndexRows(2)}
        self._draws: list[tuple] = []
        self._paints: list[tuple] = []
        self._solid_ids: dict = {}   # (r, g, b, a) -> paint
        self._images: list[np.ndarray] = []
        self._ramp_ids: dict = {}
        self._ramps: list[np.ndarray] = []
        self._npoints = 0
        self._open_layers: list[int] = []
        self._on_paths = on_paths
        # what was handed on: draws, point parts, PATH edge parts, points, edges
        self._sent = (0, 0, 0, 0, 0)

    @property
    def streaming(self) -> bool:
        """Whether PATH draws are handed on as they come (an on_paths was given): a caller
        that draws many at once should hand them over in runs of about PATH_CHUNK edges."""
        return self._on_paths is not None

    def _hand_on(self, final: bool = False) -> None:
        # inside open layers too (a clipped or masked drawing is one layer all through):
        # a run is handed on after a PATH draw, so every open layer holds a draw and none
        # can be dropped as empty later; the stream reads only the PATH draws' records,
        # and the PUSH records it also gets change only in `first`
        if self._on_paths is None:
            return
        store = self._rows[Op.PATH]
        d0, p0, e0, np0, ne0 = self._sent
        if store.count == ne0 or (not final and store.count - ne0 < PATH_CHUNK):
            return
        # joined here, where the GIL is held anyway, and kept joined for build(): the same
        # bytes are copied there once more, as they would have been; joined on the setup
        # thread instead, the copies held the GIL for 36-56 ms of f_tigerlike's flatten
        pts = np.concatenate(self._points[p0:])
        edges = np.concatenate(store.parts[e0:])
        self._points[p0:] = [pts]
        store.parts[e0:] = [edges]
        self._on_paths(d0, self._draws[d0:], pts, np0, edges)
        self._sent = (len(self._draws), len(self._points), len(store.parts), self._npoints,
                      store.count)

    def _add_points(self, pts: np.ndarray) -> int:
        pts = np.ascontiguousarray(pts, dtype=np.float64).reshape(-1, 2)
        base = self._npoints
        if base + len(pts) > MAX_POINTS:
            raise ValueError(f"a command list holds at most {MAX_POINTS} points")
        self._points.append(pts)
        self._npoints += len(pts)
        return base

    def solid_paint(self, rgba: tuple[float, float, float, float]) -> int:
        return self.solid_paints((tuple(rgba),))[0]

    def solid_paints(self, colours) -> list[int]:
        """The SOLID paint of each straight-alpha (r, g, b, a) colour, a 4-tuple of
        numbers, in order; equal colours share one paint. In bulk because b_tris10k makes
        10,000 of them. A SOLID paint's row is its colour alone (_paint_records)."""
        ids = self._solid_ids
        paints = self._paints
        got = []
        for key in colours:
            paint = ids.get(key)
            if paint is None:
                paint = ids[key] = len(paints)
                paints.append(key)
            got.append(paint)
        return got

    def image_paint(self, pixels: np.ndarray, image_to_world: Affine, opacity: float,
                    filter: ImageFilter, repeat: bool = False) -> int:
        """An IMAGE paint; `repeat` tiles the plane with it (texels wrap around)."""
        self._images.append(np.ascontiguousarray(pixels, dtype=np.uint8))
        filt = int(filter) | (IMAGE_REPEAT if repeat else 0)
        self._paints.append((PaintKind.IMAGE, filt, (1.0, 1.0, 1.0, float(opacity)),
                             len(self._images) - 1, tuple(image_to_world), 0, (0, 0, 0)))
        return len(self._paints) - 1

    def gradient_paint(self, kind: PaintKind, ramp: np.ndarray, unit_to_world: Affine,
                       radial: tuple[float, float, float], spread: Spread,
                       opacity: float) -> int:
        """A LINEAR or RADIAL paint; draws sharing a `ramp` array share one ramp image."""
        if kind not in (PaintKind.LINEAR, PaintKind.RADIAL):
            raise ValueError(f"not a gradient kind: {kind!r}")
        img = self._ramp_ids.get(id(ramp))
        if img is None:
            self._images.append(np.ascontiguousarray(ramp, dtype=np.uint8))
            img = self._ramp_ids[id(ramp)] = len(self._images) - 1
            self._ramps.append(ramp)   # keeps id(ramp) unique while the builder lives
        self._paints.append((int(kind), 0, (1.0, 1.0, 1.0, float(opacity)), img,
                             tuple(unit_to_world), int(spread), tuple(radial)))
        return len(self._paints) - 1

    def _indexed_draw(self, op: Op, points: np.ndarray, indices: np.ndarray, rule: int,
                      flags: int, paint: int, alpha: float) -> None:
        """A draw over rows of indices into `points` (nothing for no rows)."""
        store = self._rows[op]
        rows = np.asarray(indices)
        if rows.dtype != np.int32:   # int32 rows (the kernels') are offset without a widening
            rows = rows.astype(np.int64)
        rows = rows.reshape(-1, store.width)
        if len(rows) == 0:
            return
        base = self._add_points(points)
        self._draws.append((op, rule, flags, store.count, len(rows), paint, alpha))
        store.append(rows + base)
        if op == Op.PATH:
            self._hand_on()

    def indexed_draws(self, ops: np.ndarray, points: np.ndarray, npts: np.ndarray,
                      nrows: np.ndarray, edges: np.ndarray, triangles: np.ndarray, rules: list,
                      flags: list, paints: list, segments: np.ndarray | None = None,
                      alphas: list | None = None) -> None:
        """Many FILL, PATH and HAIRLINE draws at once, the same as fill(), path() and
        hairline() called for each in turn: draw i has the next npts[i] > 0 rows of `points`
        and the next nrows[i] > 0 rows of `triangles` (ops[i] == FILL), `edges` (PATH) or
        `segments` (HAIRLINE, its weight alphas[i]), indices into its own points."""
        if len(ops) == 0:
            return
        base = self._npoints + np.cumsum(npts) - npts
        self._add_points(points)
        first = np.empty(len(ops), np.int64)
        for op, rows in ((Op.FILL, triangles), (Op.PATH, edges), (Op.HAIRLINE, segments)):
            store = self._rows[op]
            sel = ops == int(op)
            first[sel] = store.count + np.cumsum(nrows[sel]) - nrows[sel]
            if sel.any():
                store.append(rows + np.repeat(base[sel], nrows[sel])[:, None])
        self._draws.extend(zip(ops.tolist(), rules, flags, first.tolist(), nrows.tolist(),
                               paints, alphas or [1.0] * len(ops)))
        self._hand_on()

    def fill(self, points: np.ndarray, triangles: np.ndarray, rule: Rule, paint: int,
             flags: int = 0) -> None:
        self._indexed_draw(Op.FILL, points, triangles, rule, flags, paint, 1.0)

    def path(self, points: np.ndarray, edges: np.ndarray, rule: Rule, paint: int,
             flags: int = 0) -> None:
        """A fill given by the directed edges (pairs of point indices) of closed contours."""
        self._indexed_draw(Op.PATH, points, edges, rule, flags, paint, 1.0)

    def hairline(self, points: np.ndarray, segments: np.ndarray, paint: int,
                 weight: float = 1.0, flags: int = 0) -> None:
        self._indexed_draw(Op.HAIRLINE, points, segments, 0, flags, paint, weight)

    def point(self, points: np.ndarray, paint: int) -> None:
        base = self._add_points(points)
        n = self._npoints - base
        if n:
            self._draws.append((Op.POINT, 0, 0, base, n, paint, 1.0))

    def push_layer(self, mode: Composite = Composite.NORMAL) -> None:
        """Open a layer composited by `mode` when its pop_layer closes it."""
        self._open_layers.append(len(self._draws))
        self._draws.append((Op.PUSH_LAYER, int(mode), 0, -1, 0, -1, 1.0))

    def pop_layer(self, opacity: float) -> None:
        push = self._open_layers.pop()
        mode = self._draws[push][1]
        if push == len(self._draws) - 1 and mode < Composite.CLIP:
            # nothing was drawn inside: drop the empty layer (an empty mask hides all)
            self._draws.pop()
            return
        pop = len(self._draws)
        op, rule, flags, _, count, paint, alpha = self._draws[push]
        self._draws[push] = (op, rule, flags, pop, count, paint, alpha)
        self._draws.append((Op.POP_LAYER, mode, 0, push, 0, -1, float(opacity)))

    def extend(self, cl: CommandList) -> None:
        """Append a built CommandList's draws after those so far: its indices (points,
        triangles, segments, edges, draws, paints, images) move past the builder's own."""
        d = cl.draws.copy()
        op = d["op"]
        rows = self._rows
        d["first"] += np.select([op == Op.FILL, op == Op.HAIRLINE, op == Op.POINT,
                                 op == Op.PATH],
                                [rows[Op.FILL].count, rows[Op.HAIRLINE].count, self._npoints,
                                 rows[Op.PATH].count],
                                len(self._draws))   # a layer's `first` is its partner draw
        d["paint"][d["paint"] >= 0] += len(self._paints)
        p = cl.paints.copy()
        p["image"][p["image"] >= 0] += len(self._images)
        self._points.append(cl.points)
        for o, a in ((Op.FILL, cl.triangles), (Op.HAIRLINE, cl.segments), (Op.PATH, cl.edges)):
            rows[o].append(a + self._npoints)
        self._draws.extend(d.tolist())
        self._paints.extend(p.tolist())
        self._images.extend(cl.images)
        self._npoints += len(cl.points)
        self._hand_on()

    def build(self) -> CommandList:
        while self._open_layers:
            self.pop_layer(1.0)
        self._hand_on(final=True)
        points = np.concatenate(self._points) if self._points else np.zeros((0, 2))
        return CommandList(
            points=points,
            triangles=self._rows[Op.FILL].array(),
            segments=self._rows[Op.HAIRLINE].array(),
            draws=_records(self._draws, DRAW_DTYPE),
            paints=_paint_records(self._paints),
            images=list(self._images),
            edges=self._rows[Op.PATH].array(),
        )

