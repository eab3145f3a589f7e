"""Markers: `marker-start` / `marker-mid` / `marker-end` as ordinary scene groups.

Input: the shape's element, its computed style and viewport, its `PathData` (user space)
and a callback that resolves a marker's children into a `Group` (the resolver's walk).
Output: `MarkerPlacer.place(el, style, path, vp)` -> a list of `Group`s, one per marker
instance, each with the transform that puts the marker's content at its vertex and, unless
`overflow` is visible, a clip to the marker's box. The content of a marker is resolved once
(per chain of markers it is nested in) and shared by all its instances.

The rules are resvg's (crates/usvg/src/parser/marker.rs), which follow SVG 2:
- every shape takes markers; start is the first MOVE, end the last vertex (a CLOSE's end is
  its subpath's start), mid every vertex in between, MOVEs and the ends of CLOSEs included;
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

from frontend.scene import Color, Group, PathData, Shape, Verb

from tilerast.affine import Affine

from .paint import group_bounds
from .transform import parse_aspect, parse_view_box, view_box_transform
from .units import length_attr, to_user

_ANGLE_UNITS = {"": 1.0, "deg": 1.0, "grad": 0.9, "rad": 180.0 / math.pi, "turn": 360.0}
_ANGLE = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)(deg|grad|rad|turn)?")
_MOVE, _LINE = int(Verb.MOVE), int(Verb.LINE)
_EPS = 1e-9   # resvg compares control points with 4-ulp f32 equality; this is as strict
# a polyline's verbs as bytes (MOVE, then LINEs), sliced to a path's length; longer paths
# than this take the general walk (`segments`)
_POLYLINE = bytes([_MOVE]) + bytes([_LINE]) * 4095


def _orient(text: str | None):
    """'auto', 'auto-start-reverse' or an angle in degrees."""
    t = (text or "").strip()
    if t in ("auto", "auto-start-reverse"):
        return t
    m = _ANGLE.fullmatch(t)
    return float(m.group(1)) * _ANGLE_UNITS[m.group(2) or ""] if m else 0.0


def segments(path: PathData) -> list[tuple]:
    """The path as ('M', p) | ('L', p) | ('C', c1, c2, p) | ('Z',), quads as cubics."""
    out, i = [], 0
    pts = [tuple(p) for p in path.points.tolist()]
    prev = start = (0.0, 0.0)
    for v in path.verbs.tolist():
        if v == Verb.MOVE:
            prev = start = pts[i]
            out.append(("M", prev))
            i += 1
        elif v == Verb.LINE:
            prev = pts[i]
            out.append(("L", prev))
            i += 1
        elif v == Verb.QUAD:
            q, p = pts[i], pts[i + 1]
            c1 = ((prev[0] + 2 * q[0]) / 3, (prev[1] + 2 * q[1]) / 3)
            c2 = ((p[0] + 2 * q[0]) / 3, (p[1] + 2 * q[1]) / 3)
            out.append(("C", c1, c2, p))
            prev = p
            i += 2
        elif v == Verb.CUBIC:
            out.append(("C", pts[i], pts[i + 1], pts[i + 2]))
            prev = pts[i + 2]
            i += 3
        else:
            out.append(("Z",))
            prev = start
    return out


def _same(a, b) -> bool:
    return abs(a[0] - b[0]) <= _EPS and abs(a[1] - b[1]) <= _EPS


def _norm(rad: float) -> float:
    v = math.fmod(rad, 2 * math.pi)
    return v + 2 * math.pi if v < 0 else v


def _angle(p1, p2, p3, p4) -> float:
    """The bisector (degrees) of the directions p1->p2 and p3->p4."""
    a_in = _norm(math.atan2(p2[1] - p1[1], p2[0] - p1[0]))
    a_out = _norm(math.atan2(p4[1] - p3[1], p4[0] - p3[0]))
    d = (a_out - a_in) * 0.5
    a = a_in + d
    if abs(d) > math.pi / 2:
        a -= math.pi
    return math.degrees(_norm(a))


def _line(p, q) -> float:
    return _angle(p, q, p, q)


def _curves(prev, c1, x, c2, nxt) -> float:
    if _same(c1, x):
        return _angle(prev, x, x, c2)
    if _same(x, c2):
        return _angle(c1, x, x, nxt)
    return _angle(c1, x, x, c2)


def _end(seg):
    return seg[-1] if seg[0] != "Z" else None


def _subpath_start(segs, idx):
    for s in reversed(segs[:idx]):
        if s[0] == "M":
            return s[1]
    return (0.0, 0.0)


def _prev_vertex(segs, idx):
    s = segs[idx - 1]
    return s[-1] if s[0] != "Z" else _subpath_start(segs, idx)


def vertex_angle(segs, idx) -> float:
    """resvg's calc_vertex_angle: the marker angle at segment `idx`."""
    if idx == 0:
        if len(segs) < 2:
            return 0.0
        (k1, *a), (k2, *b) = segs[0], segs[1]
        if k1 == "M" and k2 == "L":
            return _line(a[0], b[0])
        if k1 == "M" and k2 == "C":
            return _line(a[0], b[2]) if _same(a[0], b[0]) else _line(a[0], b[0])
        return 0.0
    s1, s2 = segs[idx - 1], segs[idx]
    if idx == len(segs) - 1:
        if s2[0] == "L":
            return _line(_prev_vertex(segs, idx), s2[1])
        if s2[0] == "C":
            return _line(s2[1], s2[3]) if _same(s2[2], s2[3]) else _line(s2[2], s2[3])
        if s2[0] == "Z" and s1[0] == "L":
            return _line(s1[1], _subpath_start(segs, idx))
        if s2[0] == "Z" and s1[0] == "C":
            nxt = _subpath_start(segs, idx)
            return _curves(_prev_vertex(segs, idx), s1[2], s1[3], nxt, nxt)
        return 0.0
    s1, s2 = segs[idx], segs[idx + 1]
    k = (s1[0], s2[0])
    if k == ("M", "L"):
        return _line(s1[1], s2[1])
    if k == ("M", "C"):
        return _line(s1[1], s2[1])
    if k == ("L", "L"):
        return _angle(_prev_vertex(segs, idx), s1[1], s1[1], s2[1])
    if k == ("C", "C"):
        return _curves(_prev_vertex(segs, idx), s1[2], s1[3], s2[1], s2[3])
    if k == ("L", "C"):
        prev = _prev_vertex(segs, idx)
        return _curves(prev, prev, s1[1], s2[1], s2[3])
    if k == ("C", "L"):
        return _curves(_prev_vertex(segs, idx), s1[2], s1[3], s2[1], s2[1])
    if k == ("L", "M"):
        return _line(_prev_vertex(segs, idx), s1[1])
    if k == ("C", "M"):
        if _same(s1[3], s1[2]):
            return _line(_prev_vertex(segs, idx), s1[3])
        return _line(s1[2], s1[3])
    if k == ("L", "Z"):
        return _angle(_prev_vertex(segs, idx), s1[1], s1[1], _subpath_start(segs, idx))
    if s2[0] == "Z" and s1[0] != "Z":
        return _line(_prev_vertex(segs, idx), _subpath_start(segs, idx))
    return 0.0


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


def _ends(path: PathData):
    """The segments that start and end markers read, for a path of one MOVE and LINEs
    (polylines, lines): the first two and the last two, in `segments`' form (the end
    angle only looks at the last segment and the vertex before it). None otherwise."""
    verbs = path.verbs
    n = len(verbs)
    # the verbs' bytes against a polyline's: one comparison, not an array test per verb
    if n < 3 or verbs.dtype != np.uint8 or verbs.tobytes() != _POLYLINE[:n]:
        return None
    pts = path.points
    p = pts[:2].tolist() + pts[max(n - 2, 2):n].tolist()
    return [("M", tuple(p[0]))] + [("L", tuple(q)) for q in p[1:]]


def marker_vertices(segs, kind: str) -> list[tuple[tuple, int]]:
    """(point, segment index) for the markers of `kind` ('start', 'mid', 'end')."""
    if not segs:
        return []
    if kind == "start":
        return [(segs[0][1], 0)] if segs[0][0] == "M" else []
    if kind == "mid":
        return [(segs[i][-1], i) for i in range(1, len(segs) - 1) if segs[i][0] != "Z"]
    last = len(segs) - 1
    if segs[last][0] in ("L", "C"):
        return [(segs[last][-1], last)]
    if segs[last][0] == "Z":
        return [(_subpath_start(segs, last), last)]
    return []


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
        segs = None if has_mid else _ends(path)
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

