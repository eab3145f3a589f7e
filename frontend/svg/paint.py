"""Paint servers: a `url(#id)` paint into a colour or a resolved gradient, as resvg does.

Input: the document's id table, parent map and style sheet (from the resolver), a `UrlPaint`,
the referencing element's computed style, its geometry (`PathData`, for objectBoundingBox)
and its viewport (for userSpaceOnUse percentages). Output: `PaintServers.paint(...)` ->
a `frontend.scene` paint (Color, LinearGradient or RadialGradient) or None (nothing drawn).

The rules (SVG 1.1 / 2, pinned down by resvg's tests):
- A reference to a missing element uses the fallback (none without one); a reference to an
  element that is not a paint server paints nothing; a pattern is frontend.svg.pattern's.
- Attributes are inherited along href (`href` before `xlink:href`, a seen-set stops loops):
  x1 y1 x2 y2 only from linearGradients, cx cy r fx fy fr only from radialGradients,
  gradientUnits, spreadMethod and gradientTransform from either; the chain ends at an
  element that is not a gradient. The stops are those of the first gradient in the chain
  that has <stop> children. fx / fy default to the resolved cx / cy.
- No stops: the fallback (none without one). One stop, a linear gradient with p1 == p2, or a
  radial gradient with r <= 0: a solid colour (the only, the last, the last stop's).
- Stop offsets are numbers or percentages (anything else is 0), clamped to 0..1 and raised
  to the previous offset. stop-color / stop-opacity come from attributes, the sheet and
  `style`; `inherit` takes the parent element's declared value, currentColor the stop's
  inherited `color` in the document tree (not where the gradient is used).
- objectBoundingBox (the default) maps gradient space through the tight bounding box of the
  shape's fill geometry (for strokes too); a box with zero width or height cannot carry such
  a gradient, so the fallback is used (none without one). userSpaceOnUse percentages are of
  the viewport (x, y, or the normalised diagonal for r and fr).
"""
from __future__ import annotations

import math
from dataclasses import replace

from frontend.scene import (Color, Group, LinearGradient, PathData, RadialGradient, Shape,
                            Spread, Verb)

from tilerast.affine import Affine

from .color import parse_color
from .style import CURRENT, INITIAL, MISSING, compute_style
from .painting import with_origin
from .transform import parse_transform
from .units import Viewport, parse_length, parse_opacity, to_user

GRADIENTS = ("linearGradient", "radialGradient")
_SPREADS = {"pad": Spread.PAD, "reflect": Spread.REFLECT, "repeat": Spread.REPEAT}
_OWN = {"x1": "linearGradient", "y1": "linearGradient", "x2": "linearGradient",
        "y2": "linearGradient", "cx": "radialGradient", "cy": "radialGradient",
        "r": "radialGradient", "fx": "radialGradient", "fy": "radialGradient",
        "fr": "radialGradient"}
_AXIS = {"x1": "x", "x2": "x", "cx": "x", "fx": "x", "y1": "y", "y2": "y", "cy": "y",
         "fy": "y", "r": "xy", "fr": "xy"}


def _href(el) -> str:
    h = (el.get("href") or el.get("xlink:href") or "").strip()
    return h[1:] if h.startswith("#") else ""


def _cubic_extrema(p0, p1, p2, p3) -> list[float]:
    """Parameters in (0, 1) where one coordinate of a cubic has zero derivative."""
    a = -p0 + 3 * p1 - 3 * p2 + p3
    b = 2 * (p0 - 2 * p1 + p2)
    c = p1 - p0
    if abs(a) < 1e-12:
        ts = [-c / b] if abs(b) > 1e-12 else []
    else:
        disc = b * b - 4 * a * c
        if disc < 0:
            return []
        s = math.sqrt(disc)
        ts = [(-b + s) / (2 * a), (-b - s) / (2 * a)]
    return [t for t in ts if 0.0 < t < 1.0]


def path_bbox(path: PathData) -> tuple[float, float, float, float] | None:
    """The tight box (x0, y0, x1, y1) of a path (curve extrema, not control points)."""
    pts = path.points
    if len(pts) == 0:
        return None
    xs, ys = [], []
    i, cur = 0, pts[0]
    for verb in path.verbs:
        if verb in (Verb.MOVE, Verb.LINE):
            cur = pts[i]
            xs.append(cur[0])
            ys.append(cur[1])
            i += 1
        elif verb in (Verb.QUAD, Verb.CUBIC):
            if verb == Verb.QUAD:   # the same curve as a cubic
                q, e = pts[i], pts[i + 1]
                c = (cur, cur + 2 / 3 * (q - cur), e + 2 / 3 * (q - e), e)
                i += 2
            else:
                c = (cur, pts[i], pts[i + 1], pts[i + 2])
                i += 3
            for axis in (0, 1):
                for t in _cubic_extrema(*(p[axis] for p in c)):
                    mt = 1 - t
                    pt = mt ** 3 * c[0] + 3 * mt * mt * t * c[1] + 3 * mt * t * t * c[2] \
                        + t ** 3 * c[3]
                    xs.append(pt[0])
                    ys.append(pt[1])
            cur = c[3]
            xs.append(cur[0])
            ys.append(cur[1])
    return min(xs), min(ys), max(xs), max(ys)


def group_bounds(group: Group, strokes: bool = False, shapes_only: bool = False):
    """The box (x0, y0, x1, y1) of a Group's shapes in its own units (usvg's bounding box:
    the transformed boxes of the paths), None when it has none. `strokes`: each path's box
    grown by the farthest its stroke reaches (a miter, square cap or join); `shapes_only`:
    None as soon as a child is neither a Group nor a Shape (an image or text, whose box is
    not known cheaply)."""
    box = None
    todo = [(group, Affine())]
    while todo:
        g, t = todo.pop()
        for c in g.children:
            ct = t @ c.transform
            if isinstance(c, Group):
                todo.append((c, ct))
                continue
            if not isinstance(c, Shape):
                if shapes_only:
                    return None
                continue
            b = path_bbox(c.path)
            if b is None:
                continue
            grow = 0.0
            if strokes and c.stroke is not None:
                grow = c.stroke.width / 2 * max(c.stroke.miter_limit, math.sqrt(2.0))
            x0, y0, x1, y1 = b[0] - grow, b[1] - grow, b[2] + grow, b[3] + grow
            pts = [ct.apply_point(x, y) for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
            xs, ys = [q[0] for q in pts], [q[1] for q in pts]
            one = (min(xs), min(ys), max(xs), max(ys))
            box = one if box is None else (min(box[0], one[0]), min(box[1], one[1]),
                                           max(box[2], one[2]), max(box[3], one[3]))
    return box


class PaintServers:
    def __init__(self, ids: dict, parent: dict, sheet, warn):
        self.ids, self.parent, self.sheet, self.warn = ids, parent, sheet, warn
        self._styles: dict = {}
        self.patterns = None   # a frontend.svg.pattern.PatternServer, set by the resolver

    def paint(self, value, style, path: PathData, vp: Viewport):
        target = self.ids.get(value.ref)
        if target is None:
            return self._fallback(value, style)
        if target.tag == "pattern":
            patt = self.patterns.pattern(target, path_bbox(path), vp)
            return self._fallback(value, style) if patt is None else patt
        if target.tag not in GRADIENTS:
            self.warn("paint reference '#%s' is not a paint server" % value.ref)
            return None
        server = self.gradient(target, vp)
        if server is None or isinstance(server, Color):
            return self._fallback(value, style) if server is None else server
        units, paint = server
        if units == "userSpaceOnUse":
            return paint
        box = path_bbox(path)
        if box is None or not (box[2] > box[0] and box[3] > box[1]):
            return self._fallback(value, style)
        to_user = Affine.translate(box[0], box[1]) @ Affine.scale(box[2] - box[0],
                                                                  box[3] - box[1])
        return replace(paint, transform=to_user @ paint.transform)

    @staticmethod
    def _fallback(value, style):
        if value.fallback is MISSING:
            return None
        return style["color"] if value.fallback is CURRENT else value.fallback

    # ------------------------------------------------------------------ gradients
    def _chain(self, el) -> list:
        """The element and the gradients it inherits from, in order, without loops."""
        chain, seen = [], set()
        while el is not None and id(el) not in seen:
            seen.add(id(el))
            chain.append(el)
            el = self.ids.get(_href(el))
        return chain

    def _attr(self, chain, name: str):
        for el in chain:
            if el.tag not in GRADIENTS or el.tag != _OWN.get(name, el.tag):
                return None
            if el.get(name) is not None:
                return el.get(name)
        return None

    def _length(self, chain, name, units, vp, default: float) -> float:
        ln = parse_length(self._attr(chain, name))
        if ln is None:
            return default
        if units == "objectBoundingBox" and ln[1] == "%":
            return ln[0] / 100.0
        return to_user(ln, vp, _AXIS[name])

    def gradient(self, el, vp: Viewport):
        """(units, LinearGradient | RadialGradient) with the gradient-space transform only,
        a Color for a one-colour gradient, or None without stops."""
        chain = self._chain(el)
        holder = next((g for g in chain if g.tag in GRADIENTS and any(
            s.tag == "stop" for s in g)), None)
        if holder is None:
            return None
        stops = self.stops(holder)
        if len(stops) == 1:
            return stops[0][1]
        units = self._attr(chain, "gradientUnits")
        units = units.strip() if units and units.strip() == "userSpaceOnUse" \
            else "objectBoundingBox"
        spread = _SPREADS.get((self._attr(chain, "spreadMethod") or "").strip(), Spread.PAD)
        gt = parse_transform(self._attr(chain, "gradientTransform")) or Affine()
        gt = with_origin(el.get("transform-origin"), vp, gt)
        if el.tag == "linearGradient":
            x1 = self._length(chain, "x1", units, vp, 0.0)
            y1 = self._length(chain, "y1", units, vp, 0.0)
            x2 = self._length(chain, "x2", units, vp, 1.0 if units != "userSpaceOnUse"
                              else vp.width)
            y2 = self._length(chain, "y2", units, vp, 0.0)
            if x1 == x2 and y1 == y2:
                return stops[-1][1]
            return units, LinearGradient(x1, y1, x2, y2, stops, spread, gt)
        half = units != "userSpaceOnUse"
        cx = self._length(chain, "cx", units, vp, 0.5 if half else vp.width / 2)
        cy = self._length(chain, "cy", units, vp, 0.5 if half else vp.height / 2)
        r = self._length(chain, "r", units, vp, 0.5 if half else vp.diagonal / 2)
        if not r > 0:
            return stops[-1][1]
        fx = self._length(chain, "fx", units, vp, cx)
        fy = self._length(chain, "fy", units, vp, cy)
        fr = max(self._length(chain, "fr", units, vp, 0.0), 0.0)
        return units, RadialGradient(cx, cy, r, fx, fy, fr, stops, spread, gt)

    # ------------------------------------------------------------------ stops
    def _declared(self, el, name: str):
        """`name` as declared on el (attribute < sheet < style), `inherit` taking the
        parent's declared value (not inherited otherwise: stop properties are not)."""
        names = {name}
        while el is not None:
            value = self.sheet.cascade(el, names, names).get(name)
            if value is None or value.strip() != "inherit":
                return value
            el = self.parent.get(el)
        return None

    def document_style(self, el) -> dict:
        """The computed style of el where it stands in the document (for currentColor),
        computed down from the nearest ancestor already known, without recursion."""
        todo = []
        while el is not None and id(el) not in self._styles:
            todo.append(el)
            el = self.parent.get(el)
        style = INITIAL if el is None else self._styles[id(el)]
        for e in reversed(todo):
            style = self._styles[id(e)] = compute_style(e, style, self.sheet)
        return style

    def stops(self, grad) -> tuple:
        out, prev = [], 0.0
        for s in grad:
            if s.tag != "stop":
                continue
            ln = parse_length(s.get("offset"))
            off = 0.0 if ln is None or ln[1] not in ("", "%") else \
                ln[0] / 100.0 if ln[1] == "%" else ln[0]
            prev = max(min(max(off, 0.0), 1.0), prev)
            text = (self._declared(s, "stop-color") or "black").strip()
            c = self.document_style(s)["color"] if text == CURRENT else parse_color(text)
            c = c or Color(0.0, 0.0, 0.0)
            a = parse_opacity(self._declared(s, "stop-opacity"))
            out.append((prev, Color(c.r, c.g, c.b, c.a * (1.0 if a is None else a))))
        return tuple(out)
