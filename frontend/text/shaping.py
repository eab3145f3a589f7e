"""Shaping a text chunk into glyph clusters: usvg's process_chunk and shape_text
(crates/usvg/src/text/layout.rs).

Input: a `chunks.Chunk` and the `fontdb.FontDB`. Output: `Shaper(db, warn)` whose
`process_chunk(chunk)` returns the chunk's `Cluster`s in visual order (one per shaped
cluster: its glyphs with their offsets in font units, its advance and width in user units
and its font's ascent and descent), and whose `faces` maps each span's font key to the face
chosen for it (`face_for`).

Per chunk: the whole chunk's text is shaped with every span's font (HarfBuzz, in bidi visual
runs), each span keeps the glyphs of its own characters, and a character the font lacks
falls back to another font that has it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from tilerast.affine import Affine

from .bidi import visual_runs


class _Glyph(NamedTuple):
    gid: int
    idx: int          # code point index in the chunk of the cluster's first character
    cluster_len: int
    advance: int
    dx: int
    dy: int
    face: object


@dataclass(slots=True)
class Cluster:
    idx: int
    char: str
    width: float
    advance: float
    ascent: float
    descent: float
    glyphs: list                  # (face, gid, (x, y) offset in font units)
    font_size: float
    has_relative_shift: bool = False
    transform: Affine = Affine()
    path_transform: Affine = Affine()
    visible: bool = True



class Shaper:
    def __init__(self, db, warn):
        self.db = db
        self.warn = warn
        self.faces: dict = {}

    def face_for(self, span):
        key = span.font_key
        if key not in self.faces:
            face = self.db.query(list(span.families), span.weight, span.font_style,
                                 span.stretch)
            listed = list(span.families)
            if face is None or not any(self.db.family_name(f).casefold()
                                       in [n.casefold() for n in face.info.families]
                                       for f in listed):
                if face is None:
                    face = self.db.any_face()
                # text with no font-family takes the default family quietly, as CSS's
                # initial value is the user agent's choice
                if face is not None and span.style["font-family"] is not None:
                    self.warn("font-family '%s' not found; '%s' is used instead"
                              % (", ".join(listed), face.info.families[0]))
            self.faces[key] = face
        return self.faces[key]

    # ------------------------------------------------------------------ shaping
    def shape_with(self, chars, face, span, lo: int = 0, hi: int | None = None) -> list:
        """chars[lo:hi] shaped with `face`, glyph idx relative to chars."""
        feats = {}
        if span.small_caps:
            feats["smcp"] = True
        if not span.kerning:
            feats["kern"] = False
        variations = self.variations(span)
        part = chars[lo:hi]
        out = []
        for start, end, rtl in visual_runs(part):
            sub = [ord(c) for c in part[start:end]]
            shaped = face.shape(sub, rtl, feats, variations)
            for i, g in enumerate(shaped):
                j = i - 1 if rtl else i + 1
                stop = shaped[j].cluster if 0 <= j < len(shaped) else len(sub)
                out.append(_Glyph(g.gid, lo + start + g.cluster, max(0, stop - g.cluster),
                                  g.advance, g.dx, g.dy, face))
        return out

    def variations(self, span) -> tuple:
        v = dict(span.variations)
        if "opsz" not in v and (span.style["font-optical-sizing"] or "auto") != "none":
            v["opsz"] = span.font_size
        return tuple(sorted(v.items()))

    def shape(self, chars, face, span) -> list:
        """usvg's shape_text: the whole text with the span's face, then with fallback faces
        for the characters it lacks. Where usvg gives up (the fallback shapes the text into
        a different number of glyphs), the missing run alone is shaped with the fallback
        and spliced in, so every character that some font has is drawn."""
        glyphs = self.shape_with(chars, face, span)
        used = [(face.info.path, face.info.index)]
        given_up: set = set()
        while True:
            k = next((i for i, g in enumerate(glyphs) if g.gid == 0 and g.idx not in given_up),
                     None)
            if k is None:
                break
            fb = self.db.fallback(chars[glyphs[k].idx], used, face)
            if fb is None:
                given_up.add(glyphs[k].idx)
                continue
            fb_glyphs = self.shape_with(chars, fb, span)
            used.append((fb.info.path, fb.info.index))
            if all(g.gid != 0 for g in fb_glyphs):
                glyphs = fb_glyphs
                break
            if len(glyphs) == len(fb_glyphs):
                glyphs = [f if g.gid == 0 and f.gid != 0 else g
                          for g, f in zip(glyphs, fb_glyphs)]
                continue
            j = k
            while j < len(glyphs) and glyphs[j].gid == 0:
                j += 1
            lo = min(g.idx for g in glyphs[k:j])
            hi = max(g.idx + max(g.cluster_len, 1) for g in glyphs[k:j])
            glyphs[k:j] = self.shape_with(chars, fb, span, lo, hi)
        for g in glyphs:
            if g.gid == 0:
                c = chars[g.idx]
                self.warn("no font has the character %s (U+%04X)" % (c, ord(c)))
        return glyphs

    def process_chunk(self, chunk) -> list:
        """usvg's process_chunk: the chunk shaped with each span's font, each span keeping
        its own characters' glyphs. Spans shaped like the first one keep the first
        shaping's glyphs as they are (usvg would put the same glyphs back), so a chunk of
        many tspans in one font is shaped once."""
        glyphs: list = []
        base_key = None
        for span in chunk.spans:
            face = self.face_for(span)
            if face is None:
                continue
            key = (id(face), span.small_caps, span.kerning, self.variations(span))
            if glyphs and key == base_key:
                continue
            new = self.shape(chunk.text, face, span)
            if not glyphs:
                glyphs, base_key = new, key
                continue
            taken = set()
            first = _first_positions(glyphs)
            it = iter(new)
            for g in it:
                if not span.start <= g.idx < span.end:
                    continue
                idx = first.get(g.idx)
                if idx is None or idx in taken:
                    continue
                taken.add(idx)
                prev_len = glyphs[idx].cluster_len
                if prev_len < g.cluster_len:
                    del glyphs[idx + 1: idx + g.cluster_len]
                elif prev_len > g.cluster_len:
                    for j in range(1, prev_len):
                        nxt = next(it, None)
                        if nxt is not None:
                            glyphs.insert(idx + j, nxt)
                glyphs[idx] = g
                if prev_len != g.cluster_len:   # positions moved: index them again
                    first = _first_positions(glyphs)
        clusters = []
        text, owner, spans = chunk.text, chunk.owner, chunk.spans
        n = len(glyphs)
        k = 0
        while k < n:
            idx = glyphs[k].idx
            j = k + 1
            while j < n and glyphs[j].idx == idx:
                j += 1
            if 0 <= idx < len(owner):   # span_at
                clusters.append(_form_cluster(glyphs[k:j], text, spans[owner[idx]].font_size))
            k = j
        return clusters


def _first_positions(glyphs) -> dict:
    """cluster index -> position of its first glyph in `glyphs`."""
    first: dict = {}
    for k, g in enumerate(glyphs):
        first.setdefault(g.idx, k)
    return first


def span_at(chunk, idx):
    return chunk.spans[chunk.owner[idx]] if 0 <= idx < len(chunk.owner) else None


def _form_cluster(glyphs, text, font_size) -> Cluster:
    x = 0
    width = advance = 0.0
    placed = []
    for g in glyphs:
        sx = font_size / g.face.upem
        placed.append((g.face, g.gid, (x + g.dx, -g.dy)))   # offset in font units
        x += g.advance
        w = g.advance * sx
        advance += w
        if w > width:   # max(width, w)
            width = w
    f = glyphs[0].face
    sc = font_size / f.upem
    return Cluster(glyphs[0].idx, text[glyphs[0].idx], width, advance, f.ascent * sc,
                    f.descent * sc, placed, font_size)

