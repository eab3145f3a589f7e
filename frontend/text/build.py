"""A <text> element into scene nodes: the entry point the resolver calls.

Input: the resolver (style sheet, ids, paints, warnings, the font database), the <text>
element with its computed style and its parent's, the viewport, its transform and the
Group to append to. Output: `build_text(...)` appends one `Group` (the element's transform,
opacity and id) holding, per span, `Shape`s in draw order as usvg flattens text: overline,
underline, the glyphs (one path for all of a span's glyphs, fill rule nonzero), then
line-through; colour glyphs (COLR, SVG documents, CBDT and sbix bitmaps) are Groups among
the glyphs. Glyph outlines come from the face's cache in font units and are placed with
one affine per glyph, so fill, stroke, gradients, clips and masks treat text as any path.
objectBoundingBox paints use the text's box from the font metrics, as usvg does; the Group
carries that box (`Group.bbox`) for filters.
"""
from __future__ import annotations

import math

import numpy as np

from frontend.glyph_cache import GlyphPath
from frontend.scene import Fill, Group, PathData, Shape
from frontend.svg.painting import paint_order_parts
from frontend.svg.pathdata import rect_path
from frontend.svg.transform import parse_transform

from tilerast.affine import Affine

from .affines import rows
from .chunks import collect_chunks
from .color import color_glyph
from .layout import layout_text


def _glyph_nodes(glyphs, warn, load_svg) -> list:
    """A span's glyphs in draw order: runs of outline glyphs as one path each, colour
    glyphs (frontend.text.color) as Groups placed by the glyph's transform; `load_svg`
    reads an SVG-in-OpenType glyph document into a Scene (None: unreadable)."""
    out, run = [], []
    for glyph in glyphs:
        face, gid, _, m = glyph
        node = color_glyph(face, gid, warn, load_svg) if face.color else None
        if node is None:
            run.append(glyph)
            continue
        if run:
            out.append(_glyph_path(run))
            run = []
        # m maps font units y up; a colour glyph's space is y down
        out.append(Group([node], transform=Affine(*m) @ Affine.scale(1.0, -1.0)))
    if run:
        out.append(_glyph_path(run))
    return out


def _glyph_path(glyphs) -> GlyphPath:
    """Glyphs as one path of instances (frontend.glyph_cache): each glyph's font (face and
    variations), id and affine from font units to user space."""
    fonts: dict = {}
    font_of = np.fromiter((fonts.setdefault((g[0], g[2]), len(fonts)) for g in glyphs),
                          np.int64, len(glyphs))
    gids = np.fromiter((g[1] for g in glyphs), np.int64, len(glyphs))
    mats = rows([g[3] for g in glyphs])
    return GlyphPath(list(fonts), font_of, gids, mats)


def _rects_path(rects) -> PathData:
    verbs, points = [], []
    for r in rects:
        verbs += [0, 1, 1, 1, 4]
        points += r
    return PathData(np.array(verbs, np.uint8), np.array(points, np.float64))


def _bbox_path(boxes) -> PathData:
    if not boxes:
        return PathData.empty()
    pts = np.concatenate([np.asarray(b, np.float64).reshape(-1, 2) for b in boxes])
    x0, y0 = pts.min(axis=0)
    x1, y1 = pts.max(axis=0)
    return rect_path(float(x0), float(y0), float(x1 - x0), float(y1 - y0))


def _document_transform(resolver, el, own: Affine) -> Affine:
    """The text's transform in the document, as usvg's abs_transform: the root viewBox's,
    its ancestors' `transform` attributes and its own (nested viewports and <use>
    offsets are left out: they rarely scale text on a path)."""
    ts = own
    anc = resolver.parent.get(el)
    while anc is not None:
        t = parse_transform(anc.get("transform"))
        if t is not None:
            ts = t @ ts
        anc = resolver.parent.get(anc)
    return resolver.root_transform @ ts


def _arc_accuracy(ts: Affine) -> float:
    """usvg's accuracy for lengths along a text path: 0.5 user units over the geometric
    mean of the text's scales in the document (tiny-skia's get_scale), at least 1; a text
    scaled up 100 times measures to 0.005 units."""
    sx, sy = math.hypot(ts.a, ts.c), math.hypot(ts.b, ts.d)
    return 0.5 / max(math.sqrt(sx * sy), 1.0)


def build_text(resolver, el, style, parent_style, vp, transform, parent: Group) -> None:
    db = resolver.fonts
    for msg in db.warnings:
        resolver.warn(msg)
    info = collect_chunks(resolver, el, style, parent_style, vp)
    if not info.chunks:
        return
    info.arc_accuracy = _arc_accuracy(_document_transform(resolver, el, transform))
    spans, boxes = layout_text(info, db, resolver.warn)
    bbox = _bbox_path(boxes)
    aa = (style["text-rendering"] or "") != "optimizeSpeed"
    group = Group(transform=transform, opacity=style["opacity"], id=el.get("id", ""))
    if not bbox.is_empty():
        (x0, y0), (x1, y1) = bbox.points.min(axis=0), bbox.points.max(axis=0)
        group.bbox = (float(x0), float(y0), float(x1), float(y1))
    for laid in spans:
        if not laid.span.visible:
            continue
        decos = {kind: (st, rects) for kind, st, rects in laid.decorations}
        nodes = []
        for kind in ("overline", "underline"):
            if kind in decos:
                nodes.append((_rects_path(decos[kind][1]), decos[kind][0]))
        nodes += [(n, laid.span.style) for n in _glyph_nodes(laid.glyphs, resolver.warn,
                                                        resolver.glyph_document)]
        if "line-through" in decos:
            nodes.append((_rects_path(decos["line-through"][1]), decos["line-through"][0]))
        for path, st in nodes:
            if isinstance(path, Group):
                group.children.append(path)
                continue
            if path.is_empty():
                continue
            fill, stroke = resolver.paints(st, bbox, vp)
            if fill is not None:
                fill = Fill(fill.paint, fill.opacity)    # text always fills nonzero
            if fill is None and stroke is None:
                continue
            # paint-order per span's path, as usvg orders each text path
            group.children.extend(paint_order_parts(Shape(path, fill, stroke, antialias=aa),
                                                    st["paint-order"], []))
    if group.children:
        parent.children.append(group)
