"""Flatten: the scene hierarchy becomes one CommandList in world space.

Input: a `Scene` and the view scale (screen pixels per world unit).
Output: a `tilerast.commands.CommandList` (world space = the canvas at scale 1).

The walk is the assignment's transform stack, kept explicit so that 20,000 nested groups do
not recurse: push (current = current @ node.transform), draw the node, visit the children,
pop. On the way:
- curves are flattened to `tolerance_px` device pixels at this view scale (0.1 px by default;
  the viewer re-flattens when the zoom has changed enough to need it);
- fills become PATH draws, their contours' directed edges (winding numbers per sample by
  sparse scanlines in the backend); a lone triangle (blended directly) and a clipped fill
  stay a signed triangle fan (FILL); a stroke becomes the loops of its outline, a PATH draw
  with the nonzero rule (frontend.stroke_outline), clipped, the triangles whose union is the
  stroke (frontend.stroke, a UNION fill); a stroke thinner than a device pixel is a hairline
  instead (a box-filtered line one pixel thick; Bresenham's with crispEdges) with its device
  width as alpha, as browsers draw thin strokes;
- a group with opacity becomes a layer, unless it holds a single paint (then the opacity is
  folded into that paint: the same pixels, without a layer); beyond MAX_LAYER_DEPTH nested
  layers the opacity is folded too, with a warning;
- a clipping viewport (nested <svg>) clips the triangles geometrically, in world space;
- a group with filters is drawn first into a device-resolution buffer, filtered, and drawn
  as one image (frontend.filters.apply);
- a group with a clip-path, mask, blend mode or isolation is a layer with mask layers
  (frontend.layers);
- consecutive plain colour fills (frontend.fill_batch), under any transforms, plain
  strokes under one transform (frontend.stroke_batch) and plain hairlines under one
  transform (frontend.hairline_batch) are drawn in bulk, to the same CommandList as one at
  a time.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from tilerast.affine import Affine
from tilerast.commands import ALIASED, CommandList, CommandListBuilder, ImageFilter, PaintKind, \
    Rule
from tilerast.gradient import gradient_ramp, unit_space

from .clip import clip_polygon, clip_segments, clip_triangles
from .curves import NO_BOX, Contours, flatten_path
from .dash import MAX_DASHES, dash_contours
from .filters.apply import Frame, draw_filtered
from .fill_batch import MIN_BATCH, add_to_run, flush_fills, is_plain_fill
from .flatten_parallel import flatten_in_parts
from .gc_pause import paused_gc
from .glyph_cache import GlyphPath, fill_glyph_path, flush_fills_and_glyphs
from .hairline_batch import flush_hairlines, flush_outlined, is_outlined_fill, \
    is_plain_hairline, segment_pairs
from .layers import has_effects, open_group
from .pattern import pattern_paint
from .scene import Color, FillRule, Group, Image, LinearGradient, Pattern, Scene, Shape
from .stroke import stroke_triangles
from .stroke_batch import device_width, flush_strokes, is_plain_stroke, joins_stroke_run
from .stroke_outline import stroke_outline
from .tessellate import fill_edges, fill_triangles, ring_edges
from tilerast.limits import GUARD_PX, MAX_LAYER_DEPTH

DEFAULT_TOLERANCE_PX = 0.1
_POP = object()
_IDENTITY = Affine()


def _own_paints(node) -> int:
    """How many separately painted things a shape or image is (a group: 0)."""
    if isinstance(node, Shape):
        return (node.fill is not None) + (node.stroke is not None)
    return 1 if isinstance(node, Image) else 0


def paint_count(group: Group, known: dict) -> int:
    """How many separately painted things a group holds, counting stops at 2. Every group
    below it gets its count in `known` (by id), children before parents, so that a walk
    asking at each of 20,000 nested groups stays linear (counting each one's subtree anew
    was quadratic: 48 s for that document)."""
    if id(group) in known:
        return known[id(group)]
    order, todo = [], [group]
    while todo:
        g = todo.pop()
        order.append(g)
        todo.extend(c for c in g.children if isinstance(c, Group) and id(c) not in known)
    for g in reversed(order):
        count = 0
        for c in g.children:
            # a blended or isolated group is a layer of its own: never folded into
            count += (2 if c.blend or c.isolate else known[id(c)]) if isinstance(c, Group) \
                else _own_paints(c)
            if count >= 2:
                break
        known[id(g)] = min(count, 2)
    return known[id(group)]


def _nan_min(v) -> float:
    """min as numpy takes it: NaN if any value is."""
    return math.nan if any(x != x for x in v) else min(v)


def _nan_max(v) -> float:
    return math.nan if any(x != x for x in v) else max(v)


class Flattener:
    """One flatten's state and the walk that fills its builder (`run`, `shape`, `image`).

    What the stages it hands work to (the fill and stroke batches, layers, filters,
    patterns, the parallel flatten) may use, and nothing else:
    - `b`: the CommandListBuilder the draws go to (its `streaming` says whether it hands
      PATH draws on as they come: a batch then draws in slices);
    - `local(ctm)` / `local_many(xforms)`: the curve tolerance and keep box, in a shape's
      own units, under one transform / many;
    - `paint(paint, opacity, ctm)`: a scene paint as the builder's paint id;
    - `fill(points, tris, rule, paint, flags, clip)`: world triangles drawn, clipped first;
    - `shape(s, ctm, opacity, clip)`: one shape drawn, as a batch draws it (its fallback);
    - `run(stack)`: a stack of nodes walked (layers, the parallel flatten's parts);
    - `view_scale`, `warnings` (appended to), `frame` and `flatten` (what an offscreen
      render matches and draws with, set by flatten_scene), `folded_deep`,
      `pattern_tiles` / `pattern_roots` (frontend.pattern's per-flatten tiles)."""

    def __init__(self, view_scale: float, tolerance_px: float, image_filter: ImageFilter,
                 warnings: list[str], canvas_world: np.ndarray, on_paths=None):
        self.b = CommandListBuilder(on_paths)
        # where curves must be accurate: the canvas plus the backend's guard band around it
        margin = GUARD_PX / view_scale if view_scale > 0 else np.inf
        lo, hi = canvas_world.min(axis=0) - margin, canvas_world.max(axis=0) + margin
        self.keep_world = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]],
                                    [lo[0], hi[1]]])
        self._keep_corners = [tuple(map(float, p)) for p in self.keep_world] \
            if np.isfinite(self.keep_world).all() else None
        self.view_scale = view_scale
        self.tol_px = tolerance_px
        self.image_filter = image_filter
        self.warnings = warnings
        self.folded_deep = False
        self.ramps: dict = {}
        self._per_ctm: dict = {}
        self.paint_counts: dict = {}   # paint_count's, by group id
        self.pattern_tiles: dict = {}   # frontend.pattern's tile images of this flatten
        self.pattern_roots: list = []

    def local(self, ctm: Affine):
        """(tolerance, keep box) in the shape's own units, computed once per transform:
        siblings share their parent's."""
        got = self._per_ctm.get(ctm)
        if got is None:
            s = ctm.max_scale() * self.view_scale
            tol = self.tol_px / s if s > 0 and math.isfinite(s) else 1.0
            box = None
            if self._keep_corners is not None and ctm.is_invertible():
                # the keep box's corners in the shape's units, in Python floats: the same
                # arithmetic as Affine.apply, without its numpy calls (a deep hierarchy has
                # a transform per group: e_xform spent 28 us a shape here)
                inv = ctm.inverse()
                xs, ys = zip(*(inv.apply_point(x, y) for x, y in self._keep_corners))
                box = np.array([_nan_min(xs), _nan_min(ys), _nan_max(xs), _nan_max(ys)])
            got = self._per_ctm[ctm] = (tol, box)
        return got

    def local_many(self, xform: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """local for many transforms at once, rows (a, b, c, d, e, f) of `xform`: their
        tolerances and keep boxes (rows of 4; infinite where local's is None), by the same
        arithmetic in numpy (tests/test_batches.py checks them against local). A fill
        batch's shapes may each have a transform of their own: e_xform's 5,462 took 100 ms
        through local."""
        a, b, c, d, e, f = (np.ascontiguousarray(col) for col in xform.T)
        with np.errstate(all="ignore"):   # overflow, inf - inf: as Python's floats do
            half = (a * a + b * b + c * c + d * d) / 2.0   # Affine.max_scale
            h = (a * a + b * b - c * c - d * d) / 2.0
            g = a * c + b * d
            s = np.sqrt(half + np.sqrt(np.maximum(h * h + g * g, 0.0))) * self.view_scale
            tol = np.where((s > 0) & np.isfinite(s), self.tol_px / s, 1.0)
            box = np.tile(NO_BOX, (len(xform), 1))
            det = a * d - b * c   # Affine.is_invertible, Affine.inverse, Affine.apply_point
            ok = np.isfinite(det) & (det != 0.0) & np.isfinite(xform).all(axis=1)
            if self._keep_corners is None or not ok.any():
                return tol, box
            ia, ib, ic, id_ = d / det, -b / det, -c / det, a / det
            ie, if_ = -(ia * e + ic * f), -(ib * e + id_ * f)
            xs = np.stack([ia * x + ic * y + ie for x, y in self._keep_corners], axis=1)
            ys = np.stack([ib * x + id_ * y + if_ for x, y in self._keep_corners], axis=1)
            box[ok] = np.stack([xs.min(axis=1), ys.min(axis=1), xs.max(axis=1),
                                ys.max(axis=1)], axis=1)[ok]
        return tol, box

    def paint(self, paint, opacity: float, ctm: Affine) -> int:
        if isinstance(paint, Color):
            return self.b.solid_paint((paint.r, paint.g, paint.b, paint.a * opacity))
        if isinstance(paint, Pattern):
            return pattern_paint(self, paint, opacity, ctm)
        if isinstance(paint, LinearGradient):
            kind, geom = PaintKind.LINEAR, (paint.x1, paint.y1, paint.x2, paint.y2)
        else:
            kind = PaintKind.RADIAL
            geom = (paint.fx, paint.fy, paint.fr, paint.cx, paint.cy, paint.r)
        if paint.stops not in self.ramps:   # one ramp per distinct stop list
            self.ramps[paint.stops] = gradient_ramp(
                [(o, (c.r, c.g, c.b, c.a)) for o, c in paint.stops])
        unit, radial = unit_space(kind, geom)
        return self.b.gradient_paint(kind, self.ramps[paint.stops], ctm @ paint.transform @ unit,
                                     radial, paint.spread, opacity)

    def fill(self, points, tris, rule, paint, flags, clip) -> None:
        if clip is not None:
            points, tris = clip_triangles(points, tris, clip)
        self.b.fill(points, tris, rule, paint, flags)

    def shape(self, s: Shape, ctm: Affine, opacity: float, clip) -> None:
        if s.point:
            if s.fill is not None:
                pts = ctm.apply(s.path.points[:1])
                if clip is None or len(clip_polygon(pts, clip)):
                    self.b.point(pts, self.paint(s.fill.paint, s.fill.opacity * opacity, ctm))
            return
        if type(s.path) is GlyphPath and clip is None and s.fill is not None and \
                fill_glyph_path(self, s, ctm, opacity):   # text's fill, from the glyph cache
            if s.stroke is None or not s.stroke.width > 0:
                return
            s = replace(s, fill=None)
        tol, box = self.local(ctm)
        contours = flatten_path(s.path, tol, box)
        if len(contours) == 0:
            return
        flags = 0 if s.antialias else ALIASED
        if s.fill is not None:
            rule = Rule.EVENODD if s.fill.rule == FillRule.EVENODD else Rule.NONZERO
            if clip is None and len(contours.points) > 3:
                edges = fill_edges(contours)
                if len(edges):
                    self.b.path(ctm.apply(contours.points), edges, rule,
                                self.paint(s.fill.paint, s.fill.opacity * opacity, ctm), flags)
            else:
                pts, tris = fill_triangles(contours)
                if len(tris):
                    self.fill(ctm.apply(pts), tris, rule,
                              self.paint(s.fill.paint, s.fill.opacity * opacity, ctm), flags,
                              clip)
        if s.stroke is not None and s.stroke.width > 0:
            st = s.stroke
            if st.dashes is not None:
                contours = self._dashed(contours, st)
            paint_alpha = st.opacity * opacity
            device_w = device_width(s, ctm, self.view_scale)
            if device_w < 1.0:
                self._hairline(contours, ctm, st, paint_alpha, device_w, flags, clip)
                return
            if clip is None:
                pts, loops = stroke_outline(contours, st.width, st.cap, st.join,
                                            st.miter_limit, tol)
                edges = ring_edges(loops)
                if len(edges):
                    self.b.path(ctm.apply(pts), edges, Rule.NONZERO,
                                self.paint(st.paint, paint_alpha, ctm), flags)
                return
            pts, tris = stroke_triangles(contours, st.width, st.cap, st.join, st.miter_limit, tol)
            if len(tris):
                self.fill(ctm.apply(pts), tris, Rule.UNION,
                          self.paint(st.paint, paint_alpha, ctm), flags, clip)

    def _dashed(self, contours: Contours, st) -> Contours:
        dashed = dash_contours(contours, st.dashes, st.dash_offset)
        if dashed is None:
            self.warnings.append("a dash pattern of more than %d dashes was drawn solid"
                                 % MAX_DASHES)
            return contours
        return dashed

    def _hairline(self, contours: Contours, ctm, st, alpha, weight, flags, clip) -> None:
        # index pairs into the contours' points, found for all contours at once: a stack
        # of arrays per contour cost a small icon's hairlines 0.1-0.3 ms a frame
        pairs = segment_pairs(contours.starts, contours.closed)
        if len(pairs) == 0:   # lone points draw no hairline
            return
        pts = ctm.apply(contours.points)
        if clip is not None:
            seg = clip_segments(pts[pairs].reshape(-1, 4), clip)
            pts, pairs = seg.reshape(-1, 2), np.arange(2 * len(seg)).reshape(-1, 2)
        if len(pairs):
            self.b.hairline(pts, pairs, self.paint(st.paint, alpha, ctm), weight, flags)

    def image(self, im: Image, ctm: Affine, opacity: float, clip) -> None:
        ih, iw = im.pixels.shape[:2]
        x, y, w, h = im.rect
        if iw == 0 or ih == 0 or w <= 0 or h <= 0:
            return
        to_world = ctm @ Affine.translate(x, y) @ Affine.scale(w / iw, h / ih)
        if not to_world.is_invertible():
            self.warnings.append("an image under a singular transform was skipped")
            return
        cx, cy, cw, ch = im.clip
        x0, y0 = max(x, cx), max(y, cy)
        x1, y1 = min(x + w, cx + cw), min(y + h, cy + ch)
        if x0 >= x1 or y0 >= y1:
            return
        quad = ctm.apply(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float64))
        filt = self.image_filter if im.smooth else ImageFilter.NEAREST
        paint = self.b.image_paint(im.pixels, to_world, opacity, filt)
        self.fill(quad, np.array([[0, 1, 2], [0, 2, 3]]), Rule.NONZERO, paint, 0, clip)

    def run(self, stack: list) -> None:
        """Walk `stack` (entries: (node, parent ctm, folded opacity, clip polygon, layer
        depth), the node possibly a list of plain fills (_push_children), or _POP after a
        layer's opacity), last entry first, into the builder.
        Consecutive plain fills under one opacity, or plain strokes under one transform
        and opacity, are drawn in bulk (frontend.fill_batch, frontend.stroke_batch), before
        anything drawn after them: groups in between, which draw nothing, do not end a
        batch (e_xform: 5,462 shapes, each in a group with a transform of its own)."""
        batch: list = []
        # (flush_strokes, ctm, opacity), or (flush_fills, None, opacity): a fill batch takes
        # shapes under any transforms, noted in `ctms` (fill_batch.add_to_run)
        batch_key = None
        ctms: list = []
        while stack:
            item = stack.pop()
            if item is not _POP:
                node, parent, opacity, clip, depth = item
                key = None
                if type(node) is list:   # a run of plain fills, under `parent` itself
                    shapes, ctm, key = node, parent, (flush_fills, None, opacity)
                    if batch_key == (flush_strokes, ctm, opacity) and \
                            all(map(joins_stroke_run, shapes)):
                        key = batch_key   # fills amid plain strokes stay in their run
                else:
                    # most nodes have no transform of their own: the product is the parent's
                    ctm = parent if node.transform == _IDENTITY else parent @ node.transform
                    if type(node) is Shape and clip is None:
                        shapes = (node,)
                        if is_plain_fill(node):
                            key = (flush_fills, None, opacity)
                            if batch_key == (flush_strokes, ctm, opacity) and \
                                    joins_stroke_run(node):
                                key = batch_key
                        elif is_plain_stroke(node, ctm, self.view_scale):
                            key = (flush_strokes, ctm, opacity)
                        elif is_plain_hairline(node, ctm, self.view_scale):
                            key = (flush_hairlines, ctm, opacity)
                        elif is_outlined_fill(node, ctm, self.view_scale):
                            key = (flush_outlined, ctm, opacity)
                if key is not None:
                    if batch and batch_key != key:
                        self._flush(batch, batch_key, ctms)
                        batch, ctms = [], []
                    batch.extend(shapes)
                    if key[1] is None:
                        add_to_run(ctms, ctm, len(shapes))
                    batch_key = key
                    continue
            # what draws ends a batch; a group only pushes its children (a layer aside)
            if batch and (item is _POP or not isinstance(node, Group)):
                self._flush(batch, batch_key, ctms)
                batch, ctms = [], []
            if item is _POP:
                op = stack.pop()   # an opacity, or what closes a clipped group (frontend.layers)
                op() if callable(op) else self.b.pop_layer(op)
                continue
            if isinstance(node, Shape):
                self.shape(node, ctm, opacity, clip)
                continue
            if isinstance(node, Image):
                self.image(node, ctm, opacity, clip)
                continue
            if node.filters and has_effects(node):
                # the filter first, then clip-path, mask and blending, as resvg applies them
                node = replace(node, children=[Group(node.children, clip=node.clip,
                                                     filters=node.filters)],
                               filters=(), clip=None)
            if node.filters:   # a pre-pass and one image draw (frontend.filters.apply)
                if batch:
                    self._flush(batch, batch_key, ctms)
                    batch, ctms = [], []
                draw_filtered(self, node, ctm, opacity, clip)
                continue
            if has_effects(node):
                if batch:
                    self._flush(batch, batch_key, ctms)
                    batch, ctms = [], []
                open_group(self, node, ctm, opacity, clip, depth, stack, _POP)
                continue
            if node.clip is not None:
                cx, cy, cw, ch = node.clip
                rect = ctm.apply(np.array([[cx, cy], [cx + cw, cy], [cx + cw, cy + ch],
                                           [cx, cy + ch]], np.float64))
                clip = rect if clip is None else clip_polygon(clip, rect)
                if len(clip) < 3:
                    continue
            child_opacity = opacity
            if node.opacity < 1.0:
                if node.opacity <= 0.0:
                    continue
                if paint_count(node, self.paint_counts) < 2:
                    child_opacity = opacity * node.opacity
                elif depth >= MAX_LAYER_DEPTH:
                    child_opacity = opacity * node.opacity
                    self.folded_deep = True
                else:
                    if batch:
                        self._flush(batch, batch_key, ctms)
                        batch, ctms = [], []
                    self.b.push_layer()
                    stack.append(node.opacity)
                    stack.append(_POP)
                    depth += 1
            _push_children(stack, node.children, ctm, child_opacity, clip, depth)
        if batch:
            self._flush(batch, batch_key, ctms)

    def _flush(self, batch: list, key: tuple, ctms: list) -> None:
        flush, ctm, opacity = key
        if flush is flush_fills:   # text's glyph paths among them go to the glyph cache
            flush_fills_and_glyphs(self, batch, ctms, opacity, flush)
            return
        flush(self, batch, ctms if ctm is None else ctm, opacity)


def _push_children(stack: list, children: list, ctm, opacity: float, clip, depth: int) -> None:
    """Push a group's children for Flattener.run, the first on top. A stretch of plain
    fills with no transform of their own (no clip) goes as one entry, its list of shapes:
    they would join one batch anyway, and b_tris10k's 10,000 polygons spent 13 ms as
    entries of their own."""
    if clip is not None or len(children) < MIN_BATCH:
        for child in reversed(children):
            stack.append((child, ctm, opacity, clip, depth))
        return
    plain = np.array([type(c) is Shape and c.transform == _IDENTITY and is_plain_fill(c)
                      for c in children])
    bounds = [0, *(np.flatnonzero(plain[1:] != plain[:-1]) + 1).tolist(), len(children)]
    for a, b in zip(reversed(bounds[:-1]), reversed(bounds[1:])):
        if plain[a]:
            stack.append((children[a:b], ctm, opacity, None, depth))
            continue
        for child in reversed(children[a:b]):
            stack.append((child, ctm, opacity, clip, depth))


FOLDED_DEEP = (f"group opacity nested deeper than {MAX_LAYER_DEPTH} layers was applied to "
               "each element separately")


def flatten_scene(scene: Scene, view_scale: float = 1.0, *,
                  tolerance_px: float = DEFAULT_TOLERANCE_PX,
                  image_filter: ImageFilter = ImageFilter.TRILINEAR,
                  base: Affine = Affine(), workers: int = 1, on_paths=None,
                  frame: Frame | None = None, pool=None) -> CommandList:
    """`base` maps the scene's canvas to world space (identity: world = canvas). `frame`
    is the device the CommandList will be drawn on (frontend.filters.apply.Frame; default:
    world scaled by view_scale), which filter pre-passes match pixel for pixel. With
    workers > 1 a large scene is flattened in parts by forked processes
    (frontend.flatten_parallel), and a scene not resolved yet is resolved in parts too
    (frontend.resolve_parallel); the result renders the same. `on_paths` is handed the
    draws as they are made (tilerast.commands.CommandListBuilder). `pool`: the render's
    TilePool, on which large filter blurs run (frontend.filters.bands)."""
    canvas = base.apply(np.array([[0.0, 0.0], [scene.width, scene.height]]))
    f = Flattener(view_scale, tolerance_px, image_filter, scene.warnings, canvas, on_paths)
    f.flatten = flatten_scene   # effects draw their content through it (frontend.offscreen)
    f.pool = pool
    f.frame = frame if frame is not None else Frame(
        Affine.scale(view_scale), max(1, math.ceil(scene.width * view_scale)),
        max(1, math.ceil(scene.height * view_scale)))
    with paused_gc():   # the build too: it turns tens of thousands of tuples into arrays
        if hasattr(scene, "resolve_run"):   # not resolved yet: frontend.svg.deferred
            from .resolve_parallel import flatten_document
            flatten_document(f, scene, base, workers)
        else:
            flatten_in_parts(f, scene.root, base, workers)
        commands = f.b.build()
    if f.folded_deep:
        scene.warnings.append(FOLDED_DEEP)
    return commands
