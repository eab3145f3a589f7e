"""Where a document's resolve walk may be cut into runs that separate processes resolve.

Input: the document's bytes, then its normalised root element (frontend.svg.parse), its
StyleSheet and a number of runs. Output: `may_cut(data)` and `worth_cutting(root)`, whether
to try; `cut_runs(root, sheet, runs)` -> a `Cut` into about that many runs of equal work in
document order (`skip(i)`: the elements run i passes over, each with its subtree), or None
where the document stays whole.

A run is a stretch of consecutive "units" in document order. The units start as the root's
children; the heaviest unit (by the work of its subtree: PATH_BYTES) is replaced by its
children while it outweighs half a run and is a plain group, so a document whose drawing
sits in one wrapper <g>, or in a few nested ones, is cut inside them. Every process walks the
groups that were opened so (each resolves their transforms and inherited style as the whole
walk does) and the units of its own run. A group is opened only if it can be no layer: a
<g> (or the root <svg>) with no opacity, clip-path, mask, filter, blend mode, isolation,
style attribute, class, unsupported property or style sheet rule. Units are never inside
defs, <use>, <symbol>, <switch>, <a>, <text>, a marker or a pattern: only <g> is opened.
A document with images, patterns or text stays whole (texels would travel back to the
parent; each process would scan the fonts), and so does one that mentions `filter`: the
filters are resolved after the whole walk (resolve_pending), so their warnings come after
all of the walk's. These are looked for in the bytes (one scan in C, where a look at each
element's attributes cost 1 us an element): a mention in a comment keeps a document whole
too.
"""
from __future__ import annotations

import re

import numpy as np

from . import unsupported

# A run costs a fork and the copy-on-write faults of what both processes touch (1,000-3,000
# faults at 3.3 us each); resolving and flattening costs 25-300 us an element. Measured on
# 2 CPUs (process CPU time, serial -> the parent's part, which is the critical path):
# 1,000 of b_tris10k's polygons 28 -> 26 ms, 600 of c_strokes2k's polylines 40 -> 36,
# 1,000 of them 53 -> 43; 300 of either lose (11 -> 15, 23 -> 22).
MIN_CUT_ELEMENTS = 1000
# A cut this lopsided (one run with most of the elements) saves too little for a fork.
MAX_RUN_SHARE = 0.75
# A unit heavier than half a run is opened: for its six runs, e_xform's wrapper and the four
# groups of a quarter of the document in it are, which leaves 16 groups of 682 elements.
OPEN_SHARE = 2
# Groups opened at most: enough for wrappers nested a few deep around a handful of heavy
# groups (e_xform opens five); each opened group is walked by every process.
MAX_OPENED = 32
# Path data weighs one element more per PATH_BYTES bytes: f_tigerlike's curved paths of 700
# bytes cost 355 us an element to resolve and flatten, b_tris10k's polygons of 60 bytes 20.
PATH_BYTES = 200
# an element with texels or fonts, in any namespace prefix (the pattern starts with a
# literal, which the regex engine seeks fast: with `filter|` in front it took 10 ms a MB)
_WHOLE_TAGS = re.compile(rb"<(?:[\w.-]+:)?(?:image|pattern|text)[\s/>]")
# An attribute that may make a group a layer or that the walk treats apart.
LAYER_KEYS = frozenset({"style", "class", "opacity", "clip-path", "mask", "filter",
                        "mix-blend-mode", "isolation"}) | unsupported.PROPERTIES.keys()


def may_cut(data: bytes) -> bool:
    """Whether the document has no image, pattern, text or filter (see above)."""
    return b"filter" not in data and _WHOLE_TAGS.search(data) is None


def worth_cutting(root) -> bool:
    """Whether the document has elements enough to repay a cut."""
    n = 0
    for _ in root.iter():
        n += 1
        if n >= MIN_CUT_ELEMENTS:
            return True
    return False


def _openable(el, sheet, tag: str = "g") -> bool:
    return el.tag == tag and LAYER_KEYS.isdisjoint(el.attrib) and not sheet.matches(el)


def _weight(el) -> float:
    return 1.0 + (len(el.get("d", "")) + len(el.get("points", ""))) / PATH_BYTES


def _weigh(el) -> float:
    """The work of `el`'s subtree, in elements (see PATH_BYTES)."""
    return sum(map(_weight, el.iter())) if len(el) else _weight(el)


def _units(root, sheet, runs: int):
    """(units, weights) in document order, the heavy plain groups opened."""
    units = list(root)
    weights = [_weigh(u) for u in units]
    total = sum(weights)
    for _ in range(MAX_OPENED):
        if not weights:
            break
        i = weights.index(max(weights))
        if weights[i] <= total / runs / OPEN_SHARE or not _openable(units[i], sheet):
            break
        kids = list(units[i])
        units[i:i + 1] = kids
        weights[i:i + 1] = [_weigh(k) for k in kids]
        total -= 1
    return units, weights


class Cut:
    """A document's units in document order and `len(cut)` runs of them: `skip(i)` is what
    run i passes over (every unit outside it)."""

    def __init__(self, units: list, bounds: list[tuple[int, int]]):
        self.units, self.bounds = units, bounds
        self.every = frozenset(units)

    def __len__(self) -> int:
        return len(self.bounds)

    def skip(self, i: int) -> frozenset:
        a, b = self.bounds[i]
        return self.every.difference(self.units[a:b])


def cut_runs(root, sheet, runs: int) -> Cut | None:
    """The document cut into about `runs` runs of equal work; None where it stays whole."""
    if runs < 2 or not _openable(root, sheet, "svg"):
        return None
    units, weights = _units(root, sheet, runs)
    total = sum(weights)
    if total < MIN_CUT_ELEMENTS:
        return None
    cum = np.cumsum(weights)
    targets = total * np.arange(1, runs) / runs
    # each cut after the unit whose end lies nearest its target
    ends = np.searchsorted(cum, targets)
    ends -= (ends > 0) & (targets - cum[np.maximum(ends - 1, 0)] < cum[ends] - targets)
    bounds = [0, *sorted(set(int(c) + 1 for c in ends if 0 <= c < len(units) - 1)), len(units)]
    pairs = list(zip(bounds, bounds[1:]))
    if len(pairs) < 2 or max(sum(weights[a:b]) for a, b in pairs) > MAX_RUN_SHARE * total:
        return None
    return Cut(units, pairs)
