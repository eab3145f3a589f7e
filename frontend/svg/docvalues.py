"""Attribute values read for a whole document at once, handed out element by element.

Input: the normalised root element (`DocumentValues(root)`). Output, per element, exactly
what the one-element readers give for its attribute:
- `transform(el)`: `transform.parse_transform(el.get("transform"))` (an Affine, or None
  when the list is invalid), the plain lists read by `transform_batch`;
- `points(el)`: `pathdata.parse_points(el.get("points"))` ((n, 2) points, error or None);
- `prime_paints()`: the `#rrggbb` fill and stroke attributes of the tree put into the style
  layer's value cache (style.prime_paints), where compute_style then finds them.
Each kind is read on its first request, for every element of the tree that has the
attribute, so a walk over part of the tree (a <use> target) gets the same values; a kind
with fewer than MIN_BATCH values is left to the one-element readers. `scope(skip)` limits
the reading to the elements outside the subtrees of `skip`: a run of a walk in parts
(frontend.resolve_parallel) reads its own elements' values, not the whole document's in
every process; an element outside the scope gets the one-element reader's value. An element or text that the batch does not read (another tree's, an invalid or
unusual value, one changed since) goes to the one-element reader.

Why: a many-element document spends most of its resolve time in Python per element;
reading all the values of a kind in a few C loops and numpy calls costs a fraction of
that (b_tris10k's 10,000 point lists, e_xform's 5,461 transform lists).
"""
from __future__ import annotations

import re

import numpy as np

from .pathdata import parse_points
from .style import prime_paints
from .transform import parse_transform
from .transform_batch import transform_lists

# parse_points's plain form (pathdata._plain_numbers), tested on the lists joined by NUL
# (which XML text never holds): any other character, two commas with only whitespace
# between them, or a comma first make a list go to parse_points
_BAD_CHAR = re.compile(r"[^0-9.eE+\-, \t\r\n\x00]")
_TWO_COMMAS = re.compile(r",[ \t\r\n]*,")
_COMMA_FIRST = re.compile(r"\x00[ \t\r\n]*,")   # (\A|\x00) took four times as long
# byte -> whether it parts numbers in a joined list: whitespace, comma, NUL
_SEPARATOR = np.zeros(256, bool)
_SEPARATOR[[ord(c) for c in " \t\r\n,\x00"]] = True


# Below this many values of a kind the one-element readers are cheaper: a batch's fixed cost
# (a few dozen numpy calls, 50-100 us) is what a few dozen texts cost one by one, and a
# 64 px icon's whole parse takes about a millisecond.
MIN_BATCH = 64


class DocumentValues:
    """One document's values, read kind by kind on the first request (see the module)."""

    def __init__(self, root):
        self.root = root
        self.skip = frozenset()
        self._transforms: dict | None = None   # element -> (its text, its Affine)
        self._points: dict | None = None       # element -> (its text, (points, None))

    def scope(self, skip: frozenset) -> None:
        """Read values from now on only for the elements outside `skip`'s subtrees."""
        self.skip = skip
        self._transforms = self._points = None

    def _elements(self):
        """The elements of the scope, in no particular order."""
        if not self.skip:
            return self.root.iter()
        return _outside(self.root, self.skip)

    def prime_paints(self) -> None:
        """The scope's `#rrggbb` fill and stroke attributes into the style layer's value
        cache at once (style.prime_paints)."""
        fills, strokes = set(), set()
        for el in self._elements():
            attrib = el.attrib
            if "fill" in attrib:
                fills.add(attrib["fill"])
            if "stroke" in attrib:
                strokes.add(attrib["stroke"])
        if len(fills) + len(strokes) >= MIN_BATCH:
            prime_paints(fills, strokes)

    def transform(self, el):
        text = el.get("transform")
        if self._transforms is None:
            els = [e for e in self._elements() if "transform" in e.attrib]
            texts = [e.get("transform") for e in els]
            # each distinct text once: a document may repeat one list thousands of times
            distinct = list(dict.fromkeys(texts))
            read = dict(zip(distinct, transform_lists(distinct) if len(distinct) >= MIN_BATCH
                            else [None] * len(distinct)))
            self._transforms = {e: (t, read[t]) for e, t in zip(els, texts)
                                if read[t] is not None}
        got = self._transforms.get(el)
        return got[1] if got is not None and got[0] is text else parse_transform(text)

    def points(self, el):
        text = el.get("points")
        if self._points is None:
            els = [e for e in self._elements() if e.get("points") and
                   (e.tag == "polygon" or e.tag == "polyline")]
            texts = [e.get("points") for e in els] if len(els) >= MIN_BATCH else []
            self._points = {e: (t, (p, None)) for e, t, p in zip(els, texts, point_lists(texts))
                            if p is not None}
        got = self._points.get(el)
        return got[1] if got is not None and got[0] is text else parse_points(text)


def _outside(root, skip: frozenset) -> list:
    """The elements of `root`'s tree that are not in `skip` or below an element of it."""
    out, stack = [], [root]
    while stack:
        el = stack.pop()
        if el not in skip:
            out.append(el)
            stack.extend(el)
    return out


def _bad_lists(joined: str, offsets: np.ndarray) -> set:
    """The indices of the joined lists that are not in the plain form."""
    at = [m.start() for m in _BAD_CHAR.finditer(joined)] + \
        [m.start() for m in _TWO_COMMAS.finditer(joined)] + \
        [m.end() - 1 for m in _COMMA_FIRST.finditer(joined)]
    if joined.lstrip(" \t\r\n").startswith(","):
        at.append(0)
    return set((np.searchsorted(offsets, at, side="right") - 1).tolist()) if at else set()


def _floats_only(text: str) -> bool:
    try:
        list(map(float, text.replace(",", " ").split()))
        return True
    except ValueError:
        return False


def number_counts(joined: str, offsets: np.ndarray) -> np.ndarray:
    """How many numbers each list of `joined` (ASCII lists of numbers, commas, whitespace,
    parted by NUL, starting at `offsets`) holds: the starts of runs of other bytes."""
    chars = np.frombuffer(joined.encode("ascii"), np.uint8)
    inside = ~_SEPARATOR[chars]
    starts = np.flatnonzero(inside[1:] & ~inside[:-1]) + 1
    if len(inside) and inside[0]:
        starts = np.concatenate(([0], starts))
    return np.bincount(np.searchsorted(offsets, starts, side="right") - 1,
                       minlength=len(offsets))


def _joined(texts: list[str], keep: list[int]) -> tuple[str, np.ndarray]:
    """The texts at `keep` parted by NUL, and where each starts."""
    joined = "\x00".join(texts[i] for i in keep)
    offsets = np.zeros(len(keep), np.int64)
    np.cumsum([len(texts[i]) + 1 for i in keep[:-1]], out=offsets[1:])
    return joined, offsets


def _tokens(joined: str) -> np.ndarray:
    """The numbers parse_points's float map reads in the joined lists, end to end (raises
    ValueError on a token that is no float)."""
    return np.array(list(map(float, joined.replace(",", " ").replace("\x00", " ").split())),
                    np.float64)


def point_lists(texts: list[str]) -> list[np.ndarray | None]:
    """Each non-empty text's points as parse_points reads a plain list without an error,
    as rows of one array for all of them; None where parse_points must read it (a list
    not in the plain form, a number past the double range, an odd count)."""
    out: list = [None] * len(texts)
    # (XML text holds no NUL; a text from elsewhere that does is read by parse_points)
    keep = [i for i, t in enumerate(texts) if t and t.isascii() and "\x00" not in t]
    for _ in range(2):   # a second time without the lists the first found not plain
        if not keep:
            return out
        joined, offsets = _joined(texts, keep)
        bad = _bad_lists(joined, offsets)
        if not bad:
            break
        keep = [i for k, i in enumerate(keep) if k not in bad]
    try:
        nums = _tokens(joined)
    except ValueError:   # a token that is no float ("1-2", a lone "e"): without its list
        keep = [i for i in keep if _floats_only(texts[i])]
        if not keep:
            return out
        joined, offsets = _joined(texts, keep)
        nums = _tokens(joined)
    count = number_counts(joined, offsets)
    if count.sum() != len(nums):
        return out
    first = np.zeros(len(keep) + 1, np.int64)
    np.cumsum(count, out=first[1:])
    ok = (count % 2 == 0) & (count > 0)
    finite = np.isfinite(nums)
    if not finite.all():
        ok[np.repeat(np.arange(len(keep)), count)[~finite]] = False
    if not ok.all():   # an odd count or an infinite number: parse_points says what is wrong
        nums = nums[np.repeat(ok, count)]
        keep = [i for i, good in zip(keep, ok.tolist()) if good]
        first = np.zeros(len(keep) + 1, np.int64)
        np.cumsum(count[ok], out=first[1:])
    rows = nums.reshape(-1, 2)
    half = (first // 2).tolist()
    for i, piece in zip(keep, map(rows.__getitem__, map(slice, half, half[1:]))):
        out[i] = piece
    return out
