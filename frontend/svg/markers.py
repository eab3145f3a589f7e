"""Markers: `marker-start` / `marker-mid` / `marker-end` as ordinary scene groups.

Input: the shape's element, its computed style and viewport, its `PathData` (user space)
and a callback that resolves a marker's children into a `Group` (the resolver's walk).
Output: `MarkerPlacer.place(el, style, path, vp)` -> a list of `Group`s, one per marker
instance, each with the transform that puts the marker's content at its vertex and, unless
`overflow` is visible, a clip to the marker's box; or, for content of plain colour fills
inside its box, the instance's copies of those `Shape`s with the transform in their
points. The content of a marker is resolved once (per chain of markers it is nested in)
and shared by all its instances; what a marker needs per stroke width, viewport and chain
(its box, scale, clip, content) is worked out once per such key (`_plan`).

The rules are resvg's (crates/usvg/src/parser/marker.rs), which follow SVG 2:
- every shape takes markers, at the vertices frontend.svg.marker_geometry finds;
- orient: an angle (deg, grad, rad, turn; anything else is 0), `auto` (the bisector of the
  incoming and outgoing directions, from control points, skipping those that coincide with
  the vertex), `auto-start-reverse` (auto, turned 180 degrees at the start);
- the instance transform is translate(vertex) . rotate(angle) . scale . translate(-refX,
  -refY), where the scale is markerUnits' (the stroke width, 1 for userSpaceOnUse) and,
  with a viewBox, the viewBox's scale into markerWidth x markerHeight times that (its
  offset is not used, as in resvg); the clip is the viewBox, else (0, 0, markerWidth,
  markerHeight), in the content's units;
- markerWidth / markerHeight default to 3; zero or negative ones draw nothing, as does a
  zero stroke width (with markerUnits=strokeWidth);
- a marker whose content refers to a marker it is already inside is skipped, warned.
"""
from __future__ import annotations

import math
import re

import numpy as np

from frontend.scene import Color, Group, PathData, Shape

from tilerast.affine import Affine

from .marker_geometry import marker_vertices, polyline_ends, segments, vertex_angle
from .paint import group_bounds
from .transform import parse_aspect, parse_view_box, view_box_transform
from .units import length_attr, to_user

_ANGLE_UNITS = {"": 1.0, "deg": 1.0, "grad": 0.9, "rad": 180.0 / math.pi, "turn": 360.0}
_ANGLE = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)(deg|grad|rad|turn)?")


def _orient(text: str | None):
    """'auto', 'auto-start-reverse' or an angle in degrees."""
    t = (text or "").strip()
    if t in ("auto", "auto-start-reverse"):
        return t
    m = _ANGLE.fullmatch(t)
    return float(m.group(1)) * _ANGLE_UNITS[m.group(2) or ""] if m else 0.0


def _instance(p, angle: float, sx: float, sy: float, ref) -> Affine:
    """translate(p) . rotate(angle) . scale(sx, sy) . translate(-ref), multiplied out."""
    if angle == 0.0:
        cs, sn = 1.0, 0.0
    else:
        r = math.radians(angle)
        cs, sn = math.cos(r), math.sin(r)
    a, b, c, d = cs * sx, sn * sx, -sn * sy, cs * sy
    return Affine(a, b, c, d, p[0] - a * ref[0] - c * ref[1], p[1] - b * ref[0] - d * ref[1])


def _placed(t, xy) -> np.ndarray:
    """A marker shape's points under the instance transform `t` (a, b, c, d, e, f); `xy`
    is the shape's points as a flat list of Python floats. Python arithmetic, not numpy's
    or a kernel's: a call for a few points costs more than the arithmetic (the same
    products and sums in the same order as Affine.apply: the same bits)."""
    a, b, c, d, e, f = t
    it = iter(xy)
    return np.array([(a * x + c * y + e, b * x + d * y + f) for x, y in zip(it, it)],
                    np.float64).reshape(-1, 2)


def _bakeable(sh: Shape, turn: Affine | None) -> tuple:
    """(shape, its points as a flat list of Python floats for _placed, and under a fixed
    orient (`turn`: the instance transform at the origin) the points turned and scaled,
    (a x + c y, b x + d y), to which an instance only adds its (e, f): the same sums in
    the same order as _placed, so the same bits, in one numpy call)."""
    pts = sh.path.points
    turned = None
    if turn is not None:
        x, y = pts[:, 0], pts[:, 1]
        turned = np.stack((turn.a * x + turn.c * y, turn.b * x + turn.d * y), axis=1)
    return sh, pts.ravel().tolist(), turned


class MarkerPlacer:
    def __init__(self, ids: dict, resolve_content, warn, mentions_context):
        self.ids, self.resolve_content, self.warn = ids, resolve_content, warn
        # marker -> whether its content paints with context paints (cached by the caller):
        # only then is the content resolved once per context, not once for every path
        self.mentions_context = mentions_context
        self.chain: tuple = ()      # the markers whose content is being resolved
        self._content: dict = {}
        self._bounds: dict = {}     # content bounds, by id of the content group
        self._layouts: dict = {}
        self._bakeable: dict = {}
        self._ref_sets: dict = {}   # (start, mid, end) references -> _refs
        self._plans: dict = {}      # see _plan
        self._shape_plans: dict = {}   # see _shape_plan

    def content(self, marker, context=None) -> Group:
        """The marker's content resolved once per chain of markers and context (None: its
        content has no context paints)."""
        key = (id(marker), tuple(id(m) for m in self.chain),
               None if context is None else context.key())
        got = self._content.get(key)
        if got is None:
            outer = self.chain
            self.chain = outer + (marker,)
            try:
                got = self._content[key] = (self.resolve_content(marker, context), context)
            finally:
                self.chain = outer
        return got[0]

    def _layout(self, marker, scale: float, vp):
        """(sx, sy, ref, clip, orient) of a marker at this stroke scale, or None when it
        draws nothing (computed once per marker, scale and viewport)."""
        mw = length_attr(marker.get("markerWidth"), vp, "x", 3.0)
        mh = length_attr(marker.get("markerHeight"), vp, "y", 3.0)
        if not (scale > 0 and mw > 0 and mh > 0):
            return None
        ref = (length_attr(marker.get("refX"), vp, "x"), length_attr(marker.get("refY"), vp, "y"))
        vb = parse_view_box(marker.get("viewBox"))
        if vb is not None:
            fit = view_box_transform(vb, parse_aspect(marker.get("preserveAspectRatio")),
                                     mw * scale, mh * scale)
            sx, sy = fit.a, fit.d
            clip = vb
        else:
            sx = sy = scale
            clip = (0.0, 0.0, mw, mh)
        if (marker.get("overflow") or "hidden").strip() not in ("hidden", "scroll"):
            clip = None
        return sx, sy, ref, clip, _orient(marker.get("orient"))

    def _content_clip(self, marker, clip, context):
        """(content, clip) for one instance: the clip dropped when the content lies inside
        it (clipping would only cost time); None when the content draws nothing."""
        content = self.content(marker, context)
        if not content.children:
            return None
        if clip is not None and _inside(content, clip, self._bounds):
            clip = None
        return content, clip

    def _refs(self, style) -> tuple:
        """((kind, marker), ...) that a style's marker properties name, and whether a mid
        marker is among them; a reference to no <marker> is warned. Cached by the three
        references (a sheet gives thousands of shapes the same ones)."""
        key = (style["marker-start"], style["marker-mid"], style["marker-end"])
        got = self._ref_sets.get(key)
        if got is None:
            refs = []
            for kind, r in zip(("start", "mid", "end"), key):
                m = None if r is None else self.ids.get(r)
                if r is not None and (m is None or m.tag != "marker"):
                    self.warn("marker reference '#%s' is not a <marker>; no marker drawn"
                              % r[:60])
                elif r is not None:
                    refs.append((kind, m))
            got = self._ref_sets[key] = (tuple(refs), any(k == "mid" for k, _ in refs))
        return got

    def _plan(self, marker, style, vp):
        """[sx, sy, ref, clip, orient, context matters, shared] of a marker on a shape of
        this stroke width and viewport, or None when it draws nothing; `shared` is filled
        at the first instance that needs no context: (content, clip, baked shapes) or
        False when the content draws nothing."""
        key = (id(marker), style["stroke-width"], vp.width, vp.height, vp.font_size,
               self.chain)
        if key not in self._plans:
            if (marker.get("markerUnits") or "").strip() == "userSpaceOnUse":
                scale = 1.0
            else:
                scale = to_user(style["stroke-width"], vp, "xy")
            lkey = (id(marker), scale, vp.width, vp.height, vp.font_size, self.chain)
            if lkey not in self._layouts:
                self._layouts[lkey] = self._layout(marker, scale, vp)
            layout = self._layouts[lkey]
            self._plans[key] = None if layout is None else \
                [*layout, self.mentions_context(marker), None]
        return self._plans[key]

    def _shared(self, marker, plan):
        """The plan's content, clip and baked shapes for instances without a context
        (resolved at the first such instance, as the content is)."""
        if plan[6] is None:
            got = self._content_clip(marker, plan[3], None)
            if got is None:
                plan[6] = False
            else:
                content, clip = got
                baked = None if clip is not None else self._baked(content)
                if baked is not None:
                    sx, sy, ref, _, orient = plan[:5]
                    turn = _instance((0.0, 0.0), orient, sx, sy, ref) \
                        if isinstance(orient, float) else None
                    baked = [_bakeable(sh, turn) for sh in baked]
                plan[6] = (content, clip, baked)
        return plan[6]

    def place(self, el, style, path: PathData, vp, context=None) -> list:
        """The marker instances of a shape; `context` (frontend.svg.context_paint) holds
        the shape's paints for context-fill / context-stroke in its markers."""
        key = (style["marker-start"], style["marker-mid"], style["marker-end"],
               style["stroke-width"], vp.width, vp.height, vp.font_size, self.chain)
        got = self._shape_plans.get(key)
        if got is None:
            got = self._shape_plans[key] = self._shape_plan(style, vp)
        plans, has_mid = got
        if not plans:
            return []
        segs = None if has_mid else polyline_ends(path)
        if segs is None:
            segs = segments(path)
        out = []
        for kind, marker, plan in plans:
            sx, sy, ref, box, orient, mentions, _ = plan
            ctx = context if context is not None and mentions else None
            for p, idx in marker_vertices(segs, kind):
                if isinstance(orient, float):
                    angle = orient
                else:
                    angle = vertex_angle(segs, idx)
                    if orient == "auto-start-reverse" and idx == 0:
                        angle = (angle + 180.0) % 360.0
                t = _instance(p, angle, sx, sy, ref)
                if ctx is None:
                    shared = self._shared(marker, plan)
                    if not shared:
                        continue
                    content, clip, baked = shared
                else:
                    # a gradient or pattern context is seen from inside this instance's
                    # transform
                    got = self._content_clip(marker, box, ctx.under(t))
                    if got is None:
                        continue
                    content, clip = got
                    baked = None if clip is not None else self._baked(content)
                    if baked is not None:
                        baked = [_bakeable(sh, None) for sh in baked]
                if baked is None:
                    out.append(Group([content], transform=t, clip=clip))
                else:   # the instance's own copy of the geometry, in the shape's units
                    for sh, xy, turned in baked:
                        pts = _placed(t, xy) if turned is None else turned + (t.e, t.f)
                        out.append(Shape(PathData(sh.path.verbs, pts), sh.fill, None,
                                         sh.transform, sh.antialias, False, sh.id))
        return out

    def _shape_plan(self, style, vp) -> tuple:
        """([(kind, marker, _plan), ...], whether a mid marker is among them) for a shape
        of this style's marker references and stroke width in this viewport and chain:
        recursive markers warned and left out, as are those that draw nothing. Its
        warnings are the same on every shape of the key, and warn() keeps one of each."""
        refs, has_mid = self._refs(style)
        plans = []
        for kind, marker in refs:
            if marker in self.chain:
                self.warn("recursive marker '%s' skipped" % marker.get("id", ""))
                continue
            plan = self._plan(marker, style, vp)
            if plan is not None:
                plans.append((kind, marker, plan))
        return plans, has_mid

    def _baked(self, content: Group):
        """The content's shapes when they can take the instance transform into their
        points: plain colour fills with no transform, stroke or effect of their own, right
        under the content group. A marker is then shapes under the path's own transform,
        which the flattener takes without a transform (and its set-up) per instance; an
        arrowhead's 10,000 instances flattened in a third of the time. None otherwise."""
        if id(content) not in self._bakeable:
            ok = all(type(c) is Shape and c.stroke is None and c.fill is not None
                     and type(c.fill.paint) is Color and c.transform == Affine()
                     and not c.point for c in content.children)
            self._bakeable[id(content)] = list(content.children) if ok else None
        return self._bakeable[id(content)]


def _inside(content: Group, clip, cache: dict) -> bool:
    if id(content) not in cache:
        # the box of all the content paints; None (images or text, not known cheaply, or
        # nothing with a box): the clip stays
        cache[id(content)] = group_bounds(content, strokes=True, shapes_only=True)
    box = cache[id(content)]
    x, y, w, h = clip
    return box is not None and x <= box[0] and y <= box[1] and box[2] <= x + w \
        and box[3] <= y + h


def has_markers(style) -> bool:
    return (style["marker-start"] is not None or style["marker-mid"] is not None
            or style["marker-end"] is not None)

