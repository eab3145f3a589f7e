"""COLR colour glyphs (v0 layers, v1 paint graphs) as SVG documents, as usvg builds them.

Input: a `Face` with COLR (and CPAL) tables and a glyph id. Output: `colr_document(face,
gid, warn)` -> the glyph as the bytes of an SVG document in font units, y up (the caller
reads it with the SVG reader and places it with the glyph's outline transform), or None
when the table has no colour glyph for it (the caller then tries SVG, bitmaps, outlines).

This is usvg 0.44's best-effort translation (crates/usvg/src/text/colr.rs over
ttf-parser's COLR painter), written over fontTools' decoded tables:
- v1 paint graphs are walked as ttf-parser walks them: PaintGlyph outlines a glyph and
  clips to it; PaintSolid and the gradients paint that outline, drawn with the transform
  in force when it was outlined, the gradient placed by `inv(outline transform) @
  current transform`; transforms compose; PaintComposite is a backdrop layer and a source
  layer with `mix-blend-mode` (isolated); a glyph's ClipBox clips it.
- v0 layers are a glyph each, clipped to itself and filled with its palette colour.
- The first palette; index 0xFFFF is the foreground, black (as usvg 0.44 passes it).
- Linear gradients use p0 and p1 (p2 is ignored), radial gradients are SVG's two-circle
  form; variable paints use their default values (usvg parses the face without variation
  coordinates); sweep gradients are not drawn (usvg neither): one warning per face.
"""
from __future__ import annotations

import math

from fontTools.misc.transform import Transform


_EXTEND = {0: "pad", 1: "repeat", 2: "reflect"}
_BLEND = {3: "normal", 13: "screen", 14: "overlay", 15: "darken", 16: "lighten",
          17: "color-dodge", 18: "color-burn", 19: "hard-light", 20: "soft-light",
          21: "difference", 22: "exclusion", 23: "multiply", 24: "hue", 25: "saturation",
          26: "color", 27: "luminosity"}   # COLR CompositeMode values -> CSS blend modes
_FOREGROUND = (0, 0, 0, 255)
_MAX_DEPTH = 64   # paint graphs nest this deep at most (ttf-parser's recursion stack holds 64)


def _num(v: float) -> str:
    return repr(float(v)) if v != int(v) else str(int(v))


def _matrix(t: Transform) -> str:
    if tuple(t) == (1, 0, 0, 1, 0, 0):
        return ""
    return ' transform="matrix(%s)"' % " ".join(_num(v) for v in t)


def _path_d(verbs, points) -> str:
    out, k = [], 0
    for v in verbs:
        n = (1, 1, 2, 3, 0)[v]
        pts = " ".join("%s %s" % (_num(x), _num(y)) for x, y in points[k:k + n])
        out.append("MLQCZ"[v] + (" " + pts if pts else ""))
        k += n
    return " ".join(out)


class _Tables:
    """A face's COLR records by base glyph name, decoded once per face."""

    def __init__(self, face):
        colr = face.tt["COLR"]
        self.ids = {name: i for i, name in enumerate(face.glyph_order)}
        self.v1, self.clips, self.v0, self.table = {}, {}, {}, None
        if colr.version == 0:
            self.v0 = {base: [(r.name, r.colorID) for r in layers]
                       for base, layers in colr.ColorLayers.items()}
            return
        t = self.table = colr.table
        if t.BaseGlyphList is not None:
            self.v1 = {r.BaseGlyph: r.Paint for r in t.BaseGlyphList.BaseGlyphPaintRecord}
        if t.ClipList is not None:
            self.clips = dict(t.ClipList.clips)
        if t.BaseGlyphRecordArray is not None and t.LayerRecordArray is not None:
            layers = t.LayerRecordArray.LayerRecord
            for r in t.BaseGlyphRecordArray.BaseGlyphRecord:
                self.v0[r.BaseGlyph] = [
                    (rec.LayerGlyph, rec.PaletteIndex)
                    for rec in layers[r.FirstLayerIndex:r.FirstLayerIndex + r.NumLayers]]


class _Painter:
    """ttf-parser's painter callbacks, writing SVG as usvg's GlyphPainter does."""

    def __init__(self, face, tables: _Tables, warn):
        self.face, self.tables, self.warn = face, tables, warn
        self.out: list[str] = []
        self.ids = 1
        self.transform = Transform()
        self.outline_transform = Transform()
        self.path = ""
        self.active: set = set()   # ids of the paints being walked: a cycle is cut there
        cpal = face.tt["CPAL"] if "CPAL" in face.tt else None
        self.palette = cpal.palettes[0] if cpal is not None and cpal.palettes else []

    # -------------------------------------------------------------- colours
    def color(self, index: int, alpha: float):
        if index == 0xFFFF:
            r, g, b, a = _FOREGROUND
        elif index < len(self.palette):
            c = self.palette[index]
            r, g, b, a = c.red, c.green, c.blue, c.alpha
        else:
            return None
        # ttf-parser's apply_alpha: a u8 truncated after the product
        return r, g, b, int(a / 255.0 * alpha * 255.0)

    # ------------------------------------------------------------- outlines
    def outline_glyph(self, name: str) -> bool:
        gid = self.tables.ids.get(name)
        verbs, points = self.face.outline(gid) if gid is not None else ((), ())
        self.path = _path_d(verbs, points)
        if self.path:
            self.outline_transform = self.transform
        return bool(self.path)

    def clip_with(self, d: str) -> None:
        cid = "cp%d" % self.ids
        self.ids += 1
        self.out.append('<clipPath id="%s"><path%s d="%s"/></clipPath><g clip-path="url(#%s)">'
                        % (cid, _matrix(self.outline_transform), d, cid))

    # ---------------------------------------------------------------- paint
    def solid(self, rgba) -> None:
        r, g, b, a = rgba
        self.out.append('<path fill="rgb(%d, %d, %d)" fill-opacity="%s"%s d="%s"/>'
                        % (r, g, b, _num(a / 255.0), _matrix(self.outline_transform),
                           self.path))

    def gradient(self, paint, linear: bool) -> None:
        gid = ("lg%d" if linear else "rg%d") % self.ids
        self.ids += 1
        line = paint.ColorLine
        o = self.outline_transform
        inv = o.inverse() if o.xx * o.yy - o.xy * o.yx else Transform()
        g_ts = inv.transform(self.transform)   # inv(outline) applied after the current one
        stops = []
        for stop in line.ColorStop:
            rgba = self.color(stop.PaletteIndex, stop.Alpha)
            if rgba is None:   # ttf-parser's stop iterator ends at a bad palette index
                break
            r, g, b, a = rgba
            stops.append('<stop offset="%s" stop-color="rgb(%d, %d, %d)" stop-opacity="%s"/>'
                         % (_num(stop.StopOffset), r, g, b, _num(a / 255.0)))
        if linear:
            geo = 'x1="%s" y1="%s" x2="%s" y2="%s"' % tuple(
                _num(v) for v in (paint.x0, paint.y0, paint.x1, paint.y1))
        else:
            geo = 'cx="%s" cy="%s" r="%s" fr="%s" fx="%s" fy="%s"' % tuple(
                _num(v) for v in (paint.x1, paint.y1, paint.r1, paint.r0, paint.x0, paint.y0))
        spread = _EXTEND.get(line.Extend, "pad")
        ts = _matrix(g_ts).replace("transform=", "gradientTransform=")
        tag = "linearGradient" if linear else "radialGradient"
        self.out.append('<%s id="%s" %s gradientUnits="userSpaceOnUse" spreadMethod="%s"%s>%s'
                        '</%s>' % (tag, gid, geo, spread, ts, "".join(stops), tag))
        self.out.append('<path fill="url(#%s)"%s d="%s"/>'
                        % (gid, _matrix(self.outline_transform), self.path))

    def walk(self, paint, depth: int = 0) -> None:
        if depth > _MAX_DEPTH or id(paint) in self.active:
            return   # too deep, or a paint inside itself (PaintColrGlyph back to its glyph)
        self.active.add(id(paint))
        try:
            self._walk(paint, depth)
        finally:
            self.active.discard(id(paint))

    def _walk(self, paint, depth: int) -> None:
        fmt = paint.Format
        # PaintVarX -> PaintX: the odd formats 3..9 and 13..31 (11 is PaintColrGlyph)
        base = fmt - 1 if fmt % 2 == 1 and (3 <= fmt <= 9 or 13 <= fmt <= 31) else fmt
        if base == 1:      # PaintColrLayers
            t = self.tables.table
            layers = t.LayerList.Paint if t is not None and t.LayerList is not None else []
            for layer in layers[paint.FirstLayerIndex:paint.FirstLayerIndex + paint.NumLayers]:
                self.walk(layer, depth + 1)
        elif base == 2:    # PaintSolid
            rgba = self.color(paint.PaletteIndex, paint.Alpha)
            if rgba is not None:
                self.solid(rgba)
        elif base in (4, 6):
            self.gradient(paint, base == 4)
        elif base == 8:
            self.warn("font '%s': sweep gradients in COLR glyphs are not drawn"
                      % self.face.info.families[0])
        elif base == 10:   # PaintGlyph: outline, clip to it, paint inside
            if self.outline_glyph(paint.Glyph):
                self.clip_with(self.path)
                self.walk(paint.Paint, depth + 1)
                self.out.append("</g>")
        elif base == 11:   # PaintColrGlyph
            self.glyph(paint.Glyph, depth + 1)
        elif 12 <= base <= 30:
            saved = self.transform
            self.transform = saved.transform(_transform_of(paint, base))
            self.walk(paint.Paint, depth + 1)
            self.transform = saved
        elif base == 32:   # PaintComposite: backdrop, then the source blended onto it
            mode = _BLEND.get(paint.CompositeMode)
            if mode is None:
                self.warn("font '%s': COLR composite mode %d is drawn as source-over"
                          % (self.face.info.families[0], paint.CompositeMode))
                mode = "normal"
            self.out.append('<g style="mix-blend-mode: normal; isolation: isolate">')
            self.walk(paint.BackdropPaint, depth + 1)
            self.out.append('<g style="mix-blend-mode: %s; isolation: isolate">' % mode)
            self.walk(paint.SourcePaint, depth + 1)
            self.out.append("</g></g>")

    def glyph(self, name: str, depth: int = 0) -> bool:
        """A base glyph's paint (v1) or layers (v0); False: the table has none for it."""
        v1 = self.tables.v1
        if name in v1:
            clip = self.tables.clips.get(name)
            if clip is not None:
                self.clip_with("M %s %s L %s %s L %s %s L %s %s Z" % tuple(_num(v) for v in (
                    clip.xMin, clip.yMin, clip.xMax, clip.yMin, clip.xMax, clip.yMax,
                    clip.xMin, clip.yMax)))
            self.walk(v1[name], depth)
            if clip is not None:
                self.out.append("</g>")
            return True
        layers = self.tables.v0.get(name)
        if layers is None:
            return False
        for name_, index in layers:
            rgba = self.color(index, 1.0)
            if rgba is None:   # ttf-parser gives up on the glyph at a bad palette index
                return False
            if self.outline_glyph(name_):
                self.clip_with(self.path)
                self.solid(rgba)
                self.out.append("</g>")
        return True


def _transform_of(paint, base: int) -> Transform:
    """The affine of a transform paint (formats 12..31), variable ones at their defaults."""
    if base == 12:
        t = paint.Transform
        return Transform(t.xx, t.yx, t.xy, t.yy, t.dx, t.dy)
    cx, cy = getattr(paint, "centerX", 0), getattr(paint, "centerY", 0)
    if base == 14:
        m = Transform().translate(paint.dx, paint.dy)
    elif base in (16, 18):
        m = Transform().scale(paint.scaleX, paint.scaleY)
    elif base in (20, 22):
        m = Transform().scale(paint.scale)
    elif base in (24, 26):
        m = Transform().rotate(math.radians(paint.angle))   # fontTools gives degrees
    else:   # 28, 30: skews
        m = Transform().skew(math.radians(-paint.xSkewAngle), math.radians(paint.ySkewAngle))
    if base in (18, 22, 26, 30):   # ... around a centre
        return Transform().translate(cx, cy).transform(m).translate(-cx, -cy)
    return m


def colr_document(face, gid: int, warn) -> bytes | None:
    name = face.glyph_order[gid] if 0 <= gid < len(face.glyph_order) else None
    if name is None:
        return None
    tables = face.color_docs.get("colr")
    if tables is None:
        tables = face.color_docs["colr"] = _Tables(face)
    painter = _Painter(face, tables, warn)
    if not painter.glyph(name):
        return None
    return ('<svg xmlns="http://www.w3.org/2000/svg"><g>%s</g></svg>'
            % "".join(painter.out)).encode("utf-8")
