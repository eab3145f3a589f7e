"""Text's glyphs as scene paths, and the cache of flattened glyphs that draws them.

Input (resolve): `GlyphPath(fonts, font_of, gids, mats)`: a span's glyphs as instances,
glyph `gids[i]` of font `fonts[font_of[i]]` (a (face, variations) pair; the face gives
`upem` and `outline(gid, variations)` -> font-unit verbs and points, y up) placed by the
affine `mats[i]` (rows a, b, c, d, e, f: font units to the text's user space). It is a
`PathData`: whatever needs the curves (strokes, clips, bounding boxes) reads `verbs` and
`points`, which are the placed outlines, made on first use.

Output (flatten): `draw_glyph_fills(flattener, shapes, ctms, paints)` draws filled glyph
paths as PATH draws (nonzero or even-odd as each fill says), appended to the flattener's
builder in order, without flattening their curves again: each glyph is flattened once per
(face, variations, size class, tolerance) into one arena of polylines, and one kernel
(`place_glyphs`) places every instance of every shape.

Size class: k = ceil(CLASS_STEPS * log2(s)) for s device pixels per font unit (the largest
singular value of the glyph-to-device map). A glyph of class k is flattened in font units
to tol / 2^(k / CLASS_STEPS); an affine map stretches no distance by more than its largest
singular value s <= 2^(k / CLASS_STEPS), so every instance stays within the tolerance on
the device, as a path flattened in place does. A class is 2^-24 of an octave wide: in
effect the exact scale, with the last bits of rounding (a glyph turned by `rotate`, whose
scale differs in its last bits) kept in one class. Wang's step counts are then those of
the glyph flattened in place, and so are the pixels, up to the rounding of evaluating a
curve in font units and placing it rather than placing it and evaluating it. (Classes an
eighth of an octave wide were tried: up to 2^(1/16) = 4.4 % more points, and h_text's
error against resvg's render grew by 0.01-0.05 %; a variable font with an optical size
axis, such as Noto Sans, is another font at every font size anyway.)
"""
from __future__ import annotations


import numpy as np

from tilerast.commands import ALIASED, Op, Rule

from .curves import flatten_path
from .fill_batch import add_to_run
from .glyph_place import place_glyphs
from .scene import FillRule, PathData, Verb

# size classes per octave of scale: see the module docstring
CLASS_STEPS = 1 << 24
# classes below this (2^-64 device px per font unit: a glyph far below a pixel) share one;
# above MAX_EM_PX at 16 units per em (the least a font may have) s is below 2^7, so
# k - MIN_CLASS < 71 * 2^24 < 2^32, which the group key packs below the font's number
MIN_CLASS = -64 * CLASS_STEPS
_KEY_SHIFT = 32
# Glyphs above this em size in device pixels are flattened in place as any path: a cached
# glyph is flattened whole, and at this size its polyline is thousands of points of which
# the canvas may show a few (an ordinary path flattens only what the keep box needs).
MAX_EM_PX = 2048.0
# The arena is emptied before it holds more points than this (64 MiB of float64 pairs):
# a page of text in a few fonts holds tens of thousands.
MAX_ARENA_POINTS = 1 << 22
# blocks of instances placed per numpy transform when the outlines are made in user space
# (GlyphPath.verbs): bounds the temporaries (a matrix row per point) to a few MB
_BLOCK = 2048

_PATH = np.uint8(Op.PATH)
MOVE, CLOSE = int(Verb.MOVE), int(Verb.CLOSE)


class GlyphPath(PathData):
    """A span's glyph instances; `verbs` and `points` (the placed outlines) on first use."""

    def __init__(self, fonts: list, font_of: np.ndarray, gids: np.ndarray, mats: np.ndarray):
        set_ = object.__setattr__   # PathData is frozen
        set_(self, "fonts", fonts)
        set_(self, "font_of", font_of)
        set_(self, "gids", gids)
        set_(self, "mats", mats)

    def is_empty(self) -> bool:
        """No instance has an outline (spaces only); found at the first inked glyph."""
        empty = self.__dict__.get("_empty")
        if empty is None:
            empty = not any(len(self.fonts[f][0].outline(g, self.fonts[f][1])[0])
                            for f, g in zip(self.font_of.tolist(), self.gids.tolist()))
            object.__setattr__(self, "_empty", empty)
        return empty

    def __getattr__(self, name):
        # called only for attributes not set: verbs and points before first use
        if name not in ("verbs", "points"):
            raise AttributeError(name)
        verbs, points = self._placed()
        object.__setattr__(self, "verbs", verbs)
        object.__setattr__(self, "points", points)
        return verbs if name == "verbs" else points

    def _placed(self) -> tuple:
        """The outlines in user space, each placed by its affine (a block of instances per
        numpy transform)."""
        verbs, points, rows, counts = [], [], [], []
        for i, (f, g) in enumerate(zip(self.font_of.tolist(), self.gids.tolist())):
            face, var = self.fonts[f]
            v, p = face.outline(g, var)
            if len(v):
                verbs.append(v)
                points.append(p)
                rows.append(i)
                counts.append(len(p))
        if not verbs:
            return np.zeros(0, np.uint8), np.zeros((0, 2), np.float64)
        placed = np.empty((sum(counts), 2), np.float64)
        at = 0
        for k in range(0, len(points), _BLOCK):
            pts = np.concatenate(points[k:k + _BLOCK])
            a, b, c, d, e, f = np.repeat(self.mats[rows[k:k + _BLOCK]], counts[k:k + _BLOCK],
                                         axis=0).T
            x, y = pts[:, 0], pts[:, 1]
            placed[at:at + len(pts), 0] = a * x + c * y + e
            placed[at:at + len(pts), 1] = b * x + d * y + f
            at += len(pts)
        return np.concatenate(verbs), placed


class GlyphArena:
    """Flattened glyphs end to end: glyph j's contours are first[j]:first[j+1], contour k's
    points points[starts[k]:starts[k+1]] (closed, 3 or more points: only those fill), and
    its flattened points' box in font units box[j] (x0, y0, x1, y1). `tables` maps (face,
    variations, class, tolerance) to an array from glyph id to arena glyph (-1: not yet)."""

    def __init__(self):
        self.clear()

    def clear(self) -> None:
        self.points = np.empty((1024, 2), np.float64)
        self.starts = np.zeros(257, np.int64)
        self.first = np.zeros(65, np.int64)
        self.box = np.empty((64, 4), np.float64)
        self.n_points = self.n_contours = self.n_glyphs = 0
        self.tables: dict = {}

    def lookup(self, face, var, k: int, tol: float, gids: np.ndarray) -> np.ndarray:
        """The arena glyphs of `gids` of this font at class k, flattening those not there
        yet (once each) to tol / 2^(k / CLASS_STEPS) font units."""
        key = (face, var, k, tol)
        index = self.tables.get(key)
        top = int(gids.max()) + 1
        if index is None or len(index) < top:
            grown = np.full(max(top, 256), -1, np.int64)
            if index is not None:
                grown[:len(index)] = index
            index = self.tables[key] = grown
        got = index[gids]
        if (got < 0).any():
            new = _distinct(gids[got < 0])
            index[new] = self._add([face.outline(g, var) for g in new.tolist()],
                                   tol / 2.0 ** (k / CLASS_STEPS))
            got = index[gids]
        return got

    def _add(self, outlines: list, tol: float) -> np.ndarray:
        """Append glyphs (font-unit (verbs, points) each) flattened to `tol`, all in one
        flatten_path call (a contour's polyline depends on its own segments alone, so
        the same as one by one); returns their arena glyph numbers. A glyph whose verbs
        do not start with MOVE (never from Face.outline's pen) is left blank."""
        g = len(outlines)
        ids = np.arange(self.n_glyphs, self.n_glyphs + g)
        outlines = [(v, p) if len(v) and v[0] == MOVE else (v[:0], p[:0]) for v, p in outlines]
        nv = np.fromiter((len(v) for v, _ in outlines), np.int64, g)
        verbs = np.concatenate([v for v, _ in outlines])
        if len(verbs) == 0:
            self._append(np.zeros((0, 2)), np.zeros(0, np.int64), np.zeros(g, np.int64))
            return ids
        c = flatten_path(PathData(verbs, np.concatenate([p for _, p in outlines])), tol)
        # contours per glyph: one per MOVE, and one where drawing goes on after a CLOSE
        # (curves._controls's implicit MOVE); a glyph's first verb is a MOVE
        prev = np.concatenate([[MOVE], verbs[:-1]])
        opens = (verbs == MOVE) | ((prev == CLOSE) & (verbs != MOVE) & (verbs != CLOSE))
        at = np.concatenate([[0], np.cumsum(opens)])
        vend = np.cumsum(nv)
        per_glyph = at[vend] - at[vend - nv]
        lens = np.diff(c.starts)
        keep = c.closed & (lens >= 3)
        glyph_of = np.repeat(np.arange(g), per_glyph)
        points = c.points[np.repeat(keep, lens)]
        self._append(points, lens[keep], np.bincount(glyph_of[keep], minlength=g))
        return ids

    def _append(self, points: np.ndarray, lens: np.ndarray, contours: np.ndarray) -> None:
        """Glyphs of `contours[j]` contours each, of `lens` points, `points` end to end."""
        j, kc, q = self.n_glyphs, self.n_contours, self.n_points
        g, nc, n = len(contours), len(lens), len(points)
        self.points = _room(self.points, q + n)
        self.starts = _room(self.starts, kc + nc + 1)
        self.first = _room(self.first, j + g + 1)
        self.box = _room(self.box, j + g)
        self.points[q:q + n] = points
        self.starts[kc + 1:kc + nc + 1] = q + np.cumsum(lens)
        self.first[j + 1:j + g + 1] = kc + np.cumsum(contours)
        counts = np.bincount(np.repeat(np.repeat(np.arange(g), contours), lens), minlength=g)
        box = np.zeros((g, 4))
        inked = counts > 0
        if inked.any():   # each glyph's points are contiguous: reduce over their runs
            at = (np.cumsum(counts) - counts)[inked]
            for axis in (0, 1):
                box[inked, axis] = np.minimum.reduceat(points[:, axis], at)
                box[inked, 2 + axis] = np.maximum.reduceat(points[:, axis], at)
        self.box[j:j + g] = box
        self.n_points, self.n_contours, self.n_glyphs = q + n, kc + nc, j + g


def _distinct(a: np.ndarray) -> np.ndarray:
    """The sorted distinct values of `a`. (np.unique imports numpy.ma on its first call,
    30-40 ms of a text render's first flatten.)"""
    s = np.sort(a)
    return s[np.concatenate([[True], s[1:] != s[:-1]])]


def _groups(key: np.ndarray):
    """(value, index of its rows) per distinct value of `key`, in sorted order: a sort,
    not a comparison per value, so a text with a scale per glyph stays linear."""
    if key.min() == key.max():   # one font at one scale: most text
        yield int(key[0]), slice(None)
        return
    order = np.argsort(key, kind="stable")
    cuts = np.flatnonzero(np.diff(key[order])) + 1
    for rows in np.split(order, cuts):
        yield int(key[rows[0]]), rows


def _room(a: np.ndarray, need: int) -> np.ndarray:
    """`a`, or a copy twice as long (or `need` rows) when it has fewer than `need` rows."""
    if len(a) >= need:
        return a
    out = np.empty((max(need, 2 * len(a)),) + a.shape[1:], a.dtype)
    out[:len(a)] = a
    return out


ARENA = GlyphArena()


class InstanceTable:
    """A run of glyph-path shapes as one table, built with a few numpy calls for the whole
    run (none per glyph): per instance its run font (`fid`, into `fonts`), glyph id, glyph-
    to-world affine `xf` (ctm @ mat) and device pixels per font unit `scale` (the largest
    singular value of xf's linear part times the view scale); shape i's instances are
    sstart[i]:sstart[i+1], and `ok[i]` says whether the cache draws it (False: an instance
    above MAX_EM_PX, or a scale that is not a positive finite number; then the shape is
    flattened in place as any path)."""

    def __init__(self, shapes: list, ctms: list, view_scale: float):
        paths = [s.path for s in shapes]
        counts = np.fromiter((len(p.gids) for p in paths), np.int64, len(paths))
        self.sstart = np.zeros(len(paths) + 1, np.int64)
        np.cumsum(counts, out=self.sstart[1:])
        fonts: dict = {}
        flat, offset = [], []   # every shape's fonts end to end, as run fonts
        for p in paths:
            offset.append(len(flat))
            flat += [fonts.setdefault(f, len(fonts)) for f in p.fonts]
        self.fonts = list(fonts)
        at = np.repeat(np.array(offset, np.int64), counts) + \
            np.concatenate([p.font_of for p in paths])
        self.fid = np.array(flat, np.int64)[at]
        self.gids = np.concatenate([p.gids for p in paths])
        m = np.concatenate([p.mats for p in paths])
        A = np.repeat(np.array(ctms, np.float64).reshape(-1, 6), counts, axis=0)
        xf = np.empty_like(m)   # ctm @ m, as Affine.__matmul__ composes
        xf[:, 0] = A[:, 0] * m[:, 0] + A[:, 2] * m[:, 1]
        xf[:, 1] = A[:, 1] * m[:, 0] + A[:, 3] * m[:, 1]
        xf[:, 2] = A[:, 0] * m[:, 2] + A[:, 2] * m[:, 3]
        xf[:, 3] = A[:, 1] * m[:, 2] + A[:, 3] * m[:, 3]
        xf[:, 4] = A[:, 0] * m[:, 4] + A[:, 2] * m[:, 5] + A[:, 4]
        xf[:, 5] = A[:, 1] * m[:, 4] + A[:, 3] * m[:, 5] + A[:, 5]
        a, b, c, d = xf[:, 0], xf[:, 1], xf[:, 2], xf[:, 3]
        with np.errstate(all="ignore"):   # Affine.max_scale, per instance
            half = (a * a + b * b + c * c + d * d) / 2.0
            h = (a * a + b * b - c * c - d * d) / 2.0
            g = a * c + b * d
            s = np.sqrt(half + np.sqrt(np.maximum(h * h + g * g, 0.0))) * view_scale
            upem = np.array([face.upem for face, _ in self.fonts], np.float64)[self.fid]
            bad = ~(np.isfinite(xf).all(axis=1) & (s > 0) & (s * upem <= MAX_EM_PX))
        self.xf, self.scale = xf, s
        self.ok = np.bincount(np.repeat(np.arange(len(paths)), counts), weights=bad,
                              minlength=len(paths)) == 0


def flush_fills_and_glyphs(fl, shapes: list, ctms: list, opacity: float,
                           flush_fills) -> None:
    """A fill batch (plain colour fills; `ctms` as frontend.fill_batch's add_to_run keeps
    them) drawn by `flush_fills` (fill_batch's), but the stretches of shapes whose paths
    are glyphs drawn through the cache, in order with the rest."""
    if not any(type(s.path) is GlyphPath for s in shapes):
        flush_fills(fl, shapes, ctms, opacity)
        return
    per_shape = [ctm for ctm, n in ctms for _ in range(n)]
    start = 0
    for i in range(1, len(shapes) + 1):
        glyphs = type(shapes[start].path) is GlyphPath
        if i == len(shapes) or (type(shapes[i].path) is GlyphPath) != glyphs:
            if glyphs:
                _fill_glyph_shapes(fl, shapes[start:i], per_shape[start:i], opacity)
            else:
                part: list = []
                for ctm in per_shape[start:i]:
                    add_to_run(part, ctm, 1)
                flush_fills(fl, shapes[start:i], part, opacity)
            start = i


def _fill_glyph_shapes(fl, shapes: list, per_shape: list, opacity: float) -> None:
    """Glyph paths filled with plain colours, shape i under per_shape[i]: through the
    cache, in stretches, or one by one as any path where the table says so."""
    table = InstanceTable(shapes, per_shape, fl.view_scale)

    def solid(ink: list) -> list:   # Flattener.paint's colours, for the shapes with ink
        fills = [shapes[i].fill for i in ink]
        return fl.b.solid_paints([(f.paint.r, f.paint.g, f.paint.b,
                                   f.paint.a * (f.opacity * opacity)) for f in fills])
    if table.ok.all():
        draw_glyph_fills(fl, shapes, table, 0, len(shapes), solid)
        return
    ok = table.ok.tolist()
    start = 0
    for i in range(1, len(shapes) + 1):
        if i < len(shapes) and ok[i] == ok[start]:
            continue
        if ok[start]:
            draw_glyph_fills(fl, shapes, table, start, i, solid)
        else:
            for j in range(start, i):
                fl.shape(shapes[j], per_shape[j], opacity, None)
        start = i


def fill_glyph_path(fl, s, ctm, opacity: float) -> bool:
    """One shape's glyph path filled through the cache, with any paint (Flattener.shape:
    a gradient or pattern fill, or a fill with a stroke); False when the table sends it
    to the ordinary flattener instead."""
    table = InstanceTable([s], [ctm], fl.view_scale)
    if not table.ok[0]:
        return False
    draw_glyph_fills(fl, [s], table, 0, 1,
                     lambda ink: [fl.paint(s.fill.paint, s.fill.opacity * opacity, ctm)])
    return True


def draw_glyph_fills(fl, shapes: list, table: InstanceTable, first: int, end: int,
                     paints) -> None:
    """Draw the filled glyph paths shapes[first:end] (`table` holds their instances) into
    `fl.b` (frontend.flatten's Flattener: `b`, `tol_px`, `keep_world`), one PATH draw per
    shape that has ink, with the paints `paints(ink)` gives for the indices (into
    `shapes`) of those shapes."""
    if ARENA.n_points > MAX_ARENA_POINTS:
        ARENA.clear()
    lo, hi = table.sstart[first], table.sstart[end]
    fid, gids, scale = table.fid[lo:hi], table.gids[lo:hi], table.scale[lo:hi]
    with np.errstate(divide="ignore"):
        k = np.maximum(np.ceil(CLASS_STEPS * np.log2(scale)), MIN_CLASS).astype(np.int64)
    key = (fid << _KEY_SHIFT) + (k - MIN_CLASS)
    glyph = np.empty(len(gids), np.int64)
    for g, sel in _groups(key):
        face, var = table.fonts[g >> _KEY_SHIFT]
        glyph[sel] = ARENA.lookup(face, var, (g & ((1 << _KEY_SHIFT) - 1)) + MIN_CLASS,
                                  fl.tol_px, gids[sel])
    keep = np.concatenate([fl.keep_world.min(axis=0), fl.keep_world.max(axis=0)])
    npts, points, edges = place_glyphs(ARENA.points, ARENA.starts, ARENA.first, ARENA.box,
                                       glyph, table.xf[lo:hi], table.sstart[first:end + 1] - lo,
                                       keep)
    ink = np.flatnonzero(npts > 0)
    if len(ink) == 0:
        return
    ink_list = (ink + first).tolist()
    fills = [shapes[i].fill for i in ink_list]
    even, nonzero = int(Rule.EVENODD), int(Rule.NONZERO)
    rules = [even if f.rule == FillRule.EVENODD else nonzero for f in fills]
    flags = [0 if shapes[i].antialias else ALIASED for i in ink_list]
    fl.b.indexed_draws(np.full(len(ink), _PATH), points, npts[ink], npts[ink], edges,
                       np.zeros((0, 3), np.int32), rules, flags, paints(ink_list))
