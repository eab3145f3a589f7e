"""Bidirectional text: a left-to-right paragraph into visual runs.

Input: a list of characters. Output: `visual_runs(chars)` -> [(start, end, rtl), ...] in
visual (left to right) order, each run a range of logical indices; HarfBuzz then shapes each
run in its own direction and returns its glyphs in visual order, as usvg does with
unicode-bidi's `visual_runs` for a paragraph of base level 0.

This is the part of the Unicode Bidirectional Algorithm (UAX #9) that plain text in SVG
needs, with no explicit embeddings: strong types set levels (L 0, R and AL 1), European and
Arabic digits after an R or AL are raised to 2, neutrals between two strong characters of
the same direction take it (digits count as R there), others the paragraph's level 0; then
rule L2 reverses every maximal run at each level from the highest down.
"""
from __future__ import annotations

import unicodedata


def levels(chars: list) -> list[int]:
    types = [unicodedata.bidirectional(c) for c in chars]
    out = [0] * len(chars)
    prev_strong = "L"
    for i, t in enumerate(types):
        if t in ("R", "AL"):
            prev_strong = "R"
            out[i] = 1
        elif t == "L":
            prev_strong = "L"
        elif t in ("EN", "AN"):
            out[i] = 2 if prev_strong == "R" else 0
    # neutrals: between two strongs of the same direction (digits are R-like after R)
    strong = [("R" if t in ("R", "AL") or (t in ("EN", "AN") and out[i] == 2) else
               "L" if t in ("L", "EN", "AN") else None) for i, t in enumerate(types)]
    i = 0
    n = len(chars)
    while i < n:
        if strong[i] is not None:
            i += 1
            continue
        j = i
        while j < n and strong[j] is None:
            j += 1
        before = strong[i - 1] if i > 0 else "L"
        after = strong[j] if j < n else "L"
        lvl = 1 if before == "R" and after == "R" else 0
        for k in range(i, j):
            out[k] = lvl
        i = j
    return out


def visual_runs(chars: list) -> list[tuple[int, int, bool]]:
    if not chars:
        return []
    if "".join(chars).isascii():   # no R or AL character: one left-to-right run
        return [(0, len(chars), False)]
    lv = levels(chars)
    if not any(lv):
        return [(0, len(chars), False)]
    runs = []
    start = 0
    for i in range(1, len(chars) + 1):
        if i == len(chars) or lv[i] != lv[start]:
            runs.append((start, i, lv[start]))
            start = i
    order = list(range(len(runs)))
    for level in range(max(lv), 0, -1):
        i = 0
        while i < len(order):
            if runs[order[i]][2] >= level:
                j = i
                while j < len(order) and runs[order[j]][2] >= level:
                    j += 1
                order[i:j] = order[i:j][::-1]
                i = j
            else:
                i += 1
    return [(runs[k][0], runs[k][1], runs[k][2] % 2 == 1) for k in order]
