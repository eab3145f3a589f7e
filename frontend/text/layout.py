"""Text chunks into positioned glyph clusters: usvg's text layout (crates/usvg/src/text/
layout.rs), step for step.

Input: a `chunks.TextInfo` and the `fontdb.FontDB`. Output: `layout_text(info, db, warn)`
-> a list of `LaidSpan`: per span the glyphs as (face, glyph id, variations, affine (a, b, c, d, e, f) from
font units, y up, to the text's user space), the decoration rectangles and the span, plus
the text's bounding box from the font metrics (for objectBoundingBox paints).

Per chunk: shape it into clusters (`shaping.Shaper`), then apply writing-mode, letter-spacing, word-spacing and
textLength, place the clusters (text-anchor, dx/dy, rotate, or along the <textPath>), and
shift each span to its baseline (baseline-shift, dominant- and alignment-baseline).
"""
from __future__ import annotations

import unicodedata
from dataclasses import dataclass, field

import numpy as np

from tilerast.affine import Affine

from .affines import apply_rows, compose, rows
from .shaping import Shaper, span_at

# usvg's script_supports_letter_spacing: cursive scripts get no letter-spacing
_NO_LETTER_SPACING = {"ARABIC", "SYRIAC", "NKO", "MANICHAEAN", "PSALTER", "MANDAIC",
                      "MONGOLIAN", "PHAGS-PA", "DEVANAGARI", "BENGALI", "GURMUKHI", "MODI",
                      "SHARADA", "SYLOTI", "TIRHUTA", "OGHAM"}
_WORD_SEPARATORS = {0x20, 0xA0, 0x1361, 0x10100, 0x10101, 0x1039F, 0x1091F}


@dataclass
class LaidSpan:
    span: object
    face: object
    glyphs: list = field(default_factory=list)   # (face, gid, variations, affine 6-list)
    decorations: list = field(default_factory=list)  # (kind, style, [corner points (4,2)])


def _script_word(c: str) -> str:
    try:
        return unicodedata.name(c).split(" ")[0]
    except ValueError:
        return ""


def _upright(c: str) -> bool:
    return unicodedata.east_asian_width(c) in ("W", "F")


class _Layout(Shaper):
    def layout(self, info) -> tuple[list, list]:
        out, boxes = [], []
        char_offset = 0
        last_x = last_y = 0.0
        for chunk in info.chunks:
            if chunk.path is None:
                x = chunk.x if chunk.x is not None else last_x
                y = chunk.y if chunk.y is not None else last_y
            else:
                x = y = 0.0
            clusters = self.process_chunk(chunk)
            if not clusters:
                char_offset += len(chunk.text)
                continue
            if info.vertical:
                _writing_mode(clusters)
            _letter_spacing(chunk, clusters)
            _word_spacing(chunk, clusters)
            _length_adjust(chunk, clusters)
            if chunk.path is None:
                cx, cy, placed = _place_linear(info, chunk, char_offset, clusters)
            else:
                cx, cy = self.place_on_path(info, chunk, char_offset, clusters)
                placed = rows([cl.transform for cl in clusters])
            text_ts = Affine()
            if info.vertical and chunk.path is None:
                text_ts = Affine.rotate(90.0, x, y)
            # each cluster's transform @ its path transform, as rows
            fulls = compose(placed, rows([cl.path_transform for cl in clusters]))
            corners = _cluster_corners(clusters, fulls)
            by_span: dict = {}
            for k, cl in enumerate(clusters):
                by_span.setdefault(chunk.owner[cl.idx], []).append(k)
            boxed = set()
            for si, span in enumerate(chunk.spans):
                face = self.faces.get(span.font_key)
                if face is None:
                    continue
                span_ts = text_ts @ Affine.translate(x, y)
                if chunk.path is None:
                    span_ts = span_ts @ Affine.translate(0.0, _baseline(span, face, info.vertical))
                laid = LaidSpan(span, face)
                if span.decoration:
                    self.decorate(laid, span, face, clusters, placed, span_ts, info.vertical,
                                  boxes)
                if len(corners) and span_ts not in boxed:   # spans on one baseline: once
                    boxed.add(span_ts)
                    a, b, c, d, e, f = span_ts
                    boxes.append(corners @ np.array([[a, b], [c, d]]) + (e, f))
                laid.glyphs = _span_glyphs(clusters, by_span.get(si, ()), fulls, span_ts,
                                           self.variations(span))
                out.append(laid)
            char_offset += len(chunk.text)
            if info.vertical and chunk.path is None:
                cx, cy = cy, cx
            last_x, last_y = x + cx, y + cy
        return out, boxes

    def decorate(self, laid, span, face, clusters, placed, span_ts, vertical, boxes) -> None:
        fs = span.font_size
        sc = fs / face.upem
        height = (face.ascent - face.descent) * sc
        offsets = {
            "underline": height / 2.0 if vertical else -face.underline_position * sc,
            "overline": -height / 2.0 if vertical else -face.ascent * sc,
            "line-through": 0.0 if vertical else -face.line_through_position * sc,
        }
        thickness = face.underline_thickness * sc
        pieces = _decoration_spans(span, clusters, placed)
        for kind in ("underline", "overline", "line-through"):
            style = span.decoration.get(kind)
            if style is None or not pieces:
                continue
            rects = []
            for width, ts in pieces:
                if not (width > 0 and thickness > 0):
                    continue
                m = span_ts @ ts @ Affine.translate(0.0, offsets[kind])
                corners = [(0, -thickness / 2), (width, -thickness / 2),
                           (width, thickness / 2), (0, thickness / 2)]
                rects.append([m.apply_point(px, py) for px, py in corners])
            if rects:
                laid.decorations.append((kind, style, rects))
                boxes.extend(rects)

    def place_on_path(self, info, chunk, char_offset, clusters):
        from .textpath import PathWalker   # only text on a path needs it (and its numpy parts)
        walker = PathWalker(chunk.path.path, info.arc_accuracy)
        start = (chunk.x if not info.vertical else chunk.y) or 0.0
        start += chunk.path.start_offset + _anchor(chunk.anchor, _length(clusters))
        offsets, adv = [], start
        for cl in clusters:
            adv += info.dx[char_offset + cl.idx]
            offsets.append(adv + cl.width / 2.0)
            adv += cl.advance
        normals = walker.at(offsets)
        last_x = last_y = 0.0
        dy = 0.0
        for cl, normal in zip(clusters, normals):
            if normal is None:
                cl.visible = False
                continue
            x, y, angle = normal
            cl.has_relative_shift = True
            orig = cl.transform
            half = cl.width / 2.0
            t = Affine.translate(x - half, y) @ Affine.rotate(angle, half, 0.0)
            cp = char_offset + cl.idx
            dy += info.dy[cp]
            span = span_at(chunk, cl.idx)
            face = self.faces.get(span.font_key) if span is not None else None
            shift = -_baseline(span, face, info.vertical) if face is not None else 0.0
            if dy != 0.0 or shift != 0.0:
                t = t @ Affine.translate(0.0, dy - shift)
            if info.rotate[cp] != 0.0:
                t = t @ Affine.rotate(info.rotate[cp])
            cl.transform = t @ orig
            last_x, last_y = x + cl.advance, y
        return last_x, last_y


def _span_glyphs(clusters, ks, fulls: np.ndarray, span_ts: Affine, variations) -> list:
    """The glyphs of the span's visible clusters `ks`: (face, gid, variations, affine row
    from font units, y up, to the text's user space: scale, flip, then place)."""
    ks = [k for k in ks if clusters[k].visible]
    if not ks:
        return []
    ts = compose(span_ts, fulls[ks])
    units, owner, ids = [], [], []
    for j, k in enumerate(ks):
        cl = clusters[k]
        for gface, gid, (tx, ty) in cl.glyphs:
            g = cl.font_size / gface.upem
            units.append((g, 0.0, 0.0, -g, g * tx, g * ty))
            owner.append(j)
            ids.append((gface, gid))
    if not units:
        return []
    mats = compose(ts[owner], rows(units)).tolist()
    return [(f, g, variations, m) for (f, g), m in zip(ids, mats)]


def _cluster_corners(clusters, fulls: np.ndarray) -> np.ndarray:
    """The corners of the visible clusters' metric boxes (0, -ascent, advance, height;
    an advance of at least 1) in chunk space, (4n, 2); `fulls` the clusters' rows."""
    seen = [k for k, cl in enumerate(clusters) if cl.visible]
    if not seen:
        return np.zeros((0, 2), np.float64)
    n = len(seen)
    adv = np.fromiter((clusters[k].advance if clusters[k].advance > 0 else 1.0
                       for k in seen), np.float64, n)
    x = np.zeros((n, 4), np.float64)
    x[:, 1] = x[:, 2] = adv
    y = np.empty((n, 4), np.float64)
    y[:, 0] = y[:, 1] = np.fromiter((-clusters[k].ascent for k in seen), np.float64, n)
    y[:, 2] = y[:, 3] = np.fromiter((-clusters[k].descent for k in seen), np.float64, n)
    px, py = apply_rows(fulls[seen], x, y)
    return np.stack([px, py], axis=-1).reshape(-1, 2)


def _length(clusters) -> float:
    return sum(c.advance for c in clusters)


def _anchor(anchor: str, width: float) -> float:
    return -width / 2.0 if anchor == "middle" else -width if anchor == "end" else 0.0


def _writing_mode(clusters) -> None:
    for cl in clusters:
        mid = (cl.ascent + cl.descent) / 2.0
        if _upright(cl.char):
            cl.path_transform = (Affine.translate(0.0, mid)
                                 @ Affine.rotate(-90.0, cl.width / 2.0, -mid))
            cl.ascent, cl.descent = cl.width / 2.0, -cl.width / 2.0
        else:
            cl.transform = cl.transform @ Affine.translate(0.0, mid)


def _letter_spacing(chunk, clusters) -> None:
    if not any(s.letter_spacing != 0.0 for s in chunk.spans):
        return
    n = len(clusters)
    for i, cl in enumerate(clusters):
        if _script_word(cl.char) in _NO_LETTER_SPACING:
            continue
        span = span_at(chunk, cl.idx)
        if span is None:
            continue
        if i != n - 1:
            cl.advance += span.letter_spacing
        if not cl.advance > 0.0:
            cl.width = cl.advance = 0.0
            cl.glyphs = []


def _word_spacing(chunk, clusters) -> None:
    if not any(s.word_spacing != 0.0 for s in chunk.spans):
        return
    for cl in clusters:
        if ord(cl.char) in _WORD_SEPARATORS:
            span = span_at(chunk, cl.idx)
            if span is not None:
                cl.advance += span.word_spacing


def _length_adjust(chunk, clusters) -> None:
    linear = chunk.path is None
    for span in chunk.spans:
        if span.text_length is None:
            continue
        idxs = sorted({k for k, c in enumerate(clusters) if span.start <= c.idx < span.end})
        if not idxs:
            continue
        width = sum(clusters[k].width for k in idxs)
        if span.length_adjust == "spacing":
            factor = (span.text_length - width) / (len(idxs) - 1) if len(idxs) > 1 else 0.0
            for k in idxs:
                clusters[k].advance = clusters[k].width + factor
        else:
            factor = span.text_length / width if width else 0.0
            if factor < 0.001:
                continue
            for k in idxs:
                clusters[k].transform = clusters[k].transform @ Affine.scale(factor, 1.0)
                if not linear:
                    clusters[k].advance *= factor
                    clusters[k].width *= factor


def _place_linear(info, chunk, offset, clusters):
    """The clusters along the line: the end point and each cluster's transform (its own,
    then its place, then its rotate) as rows."""
    x = _anchor(chunk.anchor, _length(clusters))
    y = 0.0
    moves, turns = [], []
    for k, cl in enumerate(clusters):
        cp = offset + cl.idx
        dx, dy = info.dx[cp], info.dy[cp]
        if not info.vertical:
            x += dx
            y += dy
        else:
            y -= dx
            x += dy
        cl.has_relative_shift = dx != 0.0 or dy != 0.0
        moves.append((1.0, 0.0, 0.0, 1.0, x, y))   # Affine.translate(x, y)
        if info.rotate[cp] != 0.0:
            turns.append((k, Affine.rotate(info.rotate[cp])))
            cl.has_relative_shift = True
        x += cl.advance
    placed = compose(rows([cl.transform for cl in clusters]), rows(moves))
    for k, turn in turns:
        placed[k] = compose(placed[k], turn)
    return x, y, placed


def _decoration_spans(span, clusters, placed: np.ndarray) -> list:
    """(width, transform of its first cluster) of each unbroken piece of the span's line."""
    out, started, width, ts = [], False, 0.0, Affine()
    for k, cl in enumerate(clusters):
        if span.start <= cl.idx < span.end:
            if started and cl.has_relative_shift:
                started = False
                out.append((width, ts))
            if not started:
                width, started, ts = cl.advance, True, Affine(*placed[k].tolist())
            else:
                width += cl.advance
        elif started:
            out.append((width, ts))
            started = False
    if started:
        out.append((width, ts))
    return out


def _baseline_shift(span, face) -> float:
    sc = span.font_size / face.upem
    shift = 0.0
    for b in reversed(span.baseline_shift):
        if b == "sub":
            shift -= face.subscript_offset * sc
        elif b == "super":
            shift += face.superscript_offset * sc
        else:
            shift += b
    return shift


def _alignment_shift(face, alignment: str, font_size: float) -> float:
    sc = font_size / face.upem
    asc, desc = face.ascent * sc, face.descent * sc
    if alignment in ("before-edge", "text-before-edge"):
        return asc
    if alignment in ("after-edge", "text-after-edge", "ideographic"):
        return desc
    if alignment == "middle":
        return face.x_height * sc * 0.5
    if alignment == "central":
        return asc - (asc - desc) * 0.5
    if alignment == "hanging":
        return asc * 0.8
    if alignment == "mathematical":
        return asc * 0.5
    return 0.0


def _baseline(span, face, vertical: bool) -> float:
    shift = -_baseline_shift(span, face)
    if not vertical:
        if span.alignment_baseline in ("auto", "baseline"):
            dom = span.dominant_baseline
            dom = "auto" if dom in ("use-script", "no-change", "reset-size") else dom
            shift += _alignment_shift(face, dom, span.font_size)
        else:
            shift += _alignment_shift(face, span.alignment_baseline, span.font_size)
    return shift


def layout_text(info, db, warn) -> tuple[list, list]:
    return _Layout(db, warn).layout(info)
