"""Colour glyphs: COLR, SVG-in-OpenType documents, CBDT and sbix bitmaps, as scene nodes.

Input: a `Face` and a glyph id. Output: `color_glyph(face, gid)` -> None (draw the outline)
or a scene node in the glyph's own space (font units, y down, the origin on the baseline at
the pen position), cached per face and glyph; the caller places it with the glyph's
transform, as usvg does (text/flatten.rs), trying the tables in usvg's order:
- COLR: frontend.text.colr writes the glyph's layers or paint graph as an SVG document in
  font units, y up, which is read as an SVG glyph is (and flipped into the glyph's space).
- SVG table: the document that covers the glyph is read by this renderer's own SVG reader;
  the node with id `glyph<gid>` is the glyph (the whole document when it holds one glyph).
- CBDT: the strike's PNG becomes an `Image`, scaled from the strike's pixels to font units
  and placed at its bearings (usvg's `cbdt_transform`); sbix likewise (`sbix_transform`).
A face with both COLR and SVG tables draws COLR, as usvg does.
"""
from __future__ import annotations

import struct

from frontend.scene import Group, Image
from tilerast.affine import Affine


_NONE = object()


def _find(node, wanted: str):
    todo = [node]
    while todo:
        n = todo.pop()
        if getattr(n, "id", "") == wanted:
            return n
        todo.extend(reversed(getattr(n, "children", [])))
    return None


def _svg_glyph(face, gid: int, load_svg):
    table = face.tt["SVG "]
    for doc in table.docList:
        data, start, end = doc.data, doc.startGlyphID, doc.endGlyphID
        if not start <= gid <= end:
            continue
        key = ("svgdoc", start)
        scene = face.color_docs.get(key)
        if scene is None:
            raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
            scene = load_svg(raw) or False
            face.color_docs[key] = scene
        if not scene:
            return None
        if start == end:
            return scene.root
        return _find(scene.root, "glyph%d" % gid)
    return None


def _colr_glyph(face, gid: int, warn, load_svg):
    if face.color_docs.get("colr") is False:
        return None
    from fontTools.ttLib import TTLibError   # only colour fonts need fontTools' tables

    from .colr import colr_document
    try:
        doc = colr_document(face, gid, warn)
    except (TTLibError, KeyError, IndexError, TypeError, ValueError, AttributeError,
            struct.error, AssertionError) as exc:
        warn("font '%s': its COLR table cannot be read (%s); outlines are drawn"
             % (face.info.families[0],
                str(exc.args[0] if exc.args else "").split("\n")[0][:80]
                or type(exc).__name__))
        face.color_docs["colr"] = False   # warned once: the face draws outlines from now on
        return None
    scene = load_svg(doc) if doc is not None else None
    if scene is None:
        return None
    # the document is in font units y up; the caller's placement expects y down
    return Group([scene.root], transform=Affine.scale(1.0, -1.0))


def _cbdt_glyph(face, gid: int):
    from frontend.svg.image_source import decode_image
    cbdt, cblc = face.tt["CBDT"], face.tt["CBLC"]
    name = face.glyph_order[gid]
    # the largest strike that has the glyph (usvg asks skrifa for the unscaled size)
    best = None
    for strike, data in zip(cblc.strikes, cbdt.strikeData):
        if name in data:
            ppem = strike.bitmapSizeTable.ppemX
            if best is None or ppem > best[0]:
                best = (ppem, data[name])
    if best is None:
        return None
    ppem, glyph = best
    glyph.ensureDecompiled() if hasattr(glyph, "ensureDecompiled") else None
    raw = getattr(glyph, "imageData", None)
    m = getattr(glyph, "metrics", None)
    if raw is None or m is None:
        return None
    pixels, _ = decode_image(bytes(raw))
    if pixels is None:
        return None
    h, w = pixels.shape[:2]
    s = face.upem / ppem
    t = Affine.scale(s) @ Affine.translate(m.BearingX, -m.BearingY)
    return Group([Image(pixels, (0.0, 0.0, float(w), float(h)), (0.0, 0.0, float(w), float(h)))],
                 transform=t)


def _sbix_glyph(face, gid: int):
    """usvg's sbix_transform: the largest strike's PNG, its bottom `originOffsetY` pixels
    above the baseline, shifted by the glyph's outline box (0.128 em down when the box's
    bottom is 0 or there is no outline)."""
    from frontend.svg.image_source import decode_image
    name = face.glyph_order[gid]
    for ppem in sorted(face.tt["sbix"].strikes, reverse=True):
        glyph = face.tt["sbix"].strikes[ppem].glyphs.get(name)
        if glyph is None or glyph.graphicType != "png " or not glyph.imageData:
            continue
        pixels, _ = decode_image(bytes(glyph.imageData))
        if pixels is None:
            return None
        h, w = pixels.shape[:2]
        _, pts = face.outline(gid)
        # the outline's box in whole font units (skrifa's i16 bounds, truncated)
        x_min, y_min = (int(v) for v in pts.min(axis=0)) if len(pts) else (0, 0)
        dy = 0.128 * face.upem if y_min == 0 else -y_min
        t = (Affine.translate(-x_min, dy) @ Affine.scale(face.upem / ppem)
             @ Affine.translate(glyph.originOffsetX, -h - glyph.originOffsetY))
        rect = (0.0, 0.0, float(w), float(h))
        return Group([Image(pixels, rect, rect)], transform=t)
    return None


def color_glyph(face, gid: int, warn, load_svg):
    hit = face.color_glyphs.get(gid, _NONE)
    if hit is not _NONE:
        return hit
    node = None
    if "COLR" in face.tt:
        node = _colr_glyph(face, gid, warn, load_svg)
    if node is None and "SVG " in face.tt:
        node = _svg_glyph(face, gid, load_svg)
    if node is None and "CBDT" in face.tt and "CBLC" in face.tt:
        node = _cbdt_glyph(face, gid)
    if node is None and "sbix" in face.tt:
        node = _sbix_glyph(face, gid)
    face.color_glyphs[gid] = node
    return node
