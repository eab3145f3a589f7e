"""Every `transform` attribute of a document read in one pass, numbers and matrices in numpy.

Input: a list of transform attribute texts (`transform_lists(texts)`). Output: a list of the
same length holding, for each text, the `Affine` that `transform.parse_transform(text)`
gives, bit for bit, or None where this reader leaves the text to parse_transform (anything
but the plain form, non-ASCII text, numbers or products past the double range, blank text).

Why: e_xform's 5,461 groups each carry a distinct list of four items, so parse_transform's
cache never hits and its plain reader costs 12 us a list in Python (65 ms). Here the lists
are checked by one regular expression match each, parted by a few str methods over their
joined text, their numbers read by one `float` map, and the items composed with numpy column by column: item k of every list at once, with
the same multiplications and additions, in the same order, as `Affine.__matmul__` and
`transform._plain_transform` (so the doubles are the same). Only the cosine and sine of
`rotate(a)` are taken with `math`, item by item, as parse_transform takes them.
"""
from __future__ import annotations

import math
import re
from itertools import chain, repeat

import numpy as np

from tilerast.affine import Affine

from .transform import ARITY, PLAIN_BODY, WSP, item_affine

_NAMES = ("translate", "scale", "rotate", "matrix", "skewX", "skewY")
_CODE = {name: k for k, name in enumerate(_NAMES)}
_TRANSLATE, _SCALE, _ROTATE = 0, 1, 2
_ITEM = r"(?:%s)%s\(%s%s%s\)" % ("|".join(_NAMES), WSP, WSP, PLAIN_BODY.pattern, WSP)
# one list in the plain form: items apart by whitespace and at most one comma (or nothing),
# no comma last; NUL never occurs in XML text, so it parts the joined lists
_LIST = r"%s%s(?:%s,?%s%s)*%s" % (WSP, _ITEM, WSP, WSP, _ITEM, WSP)
_ONE_LIST = re.compile(_LIST)
# (function code, argument count) -> allowed, from transform.ARITY (counts of 7 and more
# are looked up as 7: none is allowed)
_ARITY_OK = np.zeros((len(_NAMES), 8), bool)
for _name, _counts in ARITY.items():
    _ARITY_OK[_CODE[_name], list(_counts)] = True
_STRIP = " \t\r\n,\x00"   # what stands around a function name in the joined lists


def transform_lists(texts: list[str]) -> list[Affine | None]:
    """The Affine of each text as parse_transform reads it; None: not read here."""
    out: list = [None] * len(texts)
    # one match a text (1.5 us): one match over the joined texts took three times as long
    keep = [i for i, t in enumerate(texts) if t.isascii() and _ONE_LIST.fullmatch(t)]
    if keep:
        for i, affine in zip(keep, _compose([texts[i] for i in keep])):
            out[i] = affine
    return out


def _compose(lists: list[str]) -> list[Affine | None]:
    """The Affines of plain lists (None where one is not read here)."""
    n = len(lists)
    # C loops only (map over str methods): "name ( body ) , name ( body )" parted at the
    # parentheses gives the names and the bodies in turn (a plain list has no other ones)
    per_list = np.array(list(map(str.count, lists, repeat("("))), np.int64)
    parts = "\x00".join(lists).replace(")", "(").split("(")
    names = list(map(str.strip, parts[0:-1:2], repeat(_STRIP)))
    split = list(map(str.split, map(str.replace, parts[1::2], repeat(","), repeat(" "))))
    count = np.array(list(map(len, split)), np.int64)
    nums = np.array(list(map(float, chain.from_iterable(split))), np.float64)
    code = np.array([_CODE[name] for name in names], np.int64)
    list_of = np.repeat(np.arange(n), per_list)   # each item's list
    first_item = np.zeros(n + 1, np.int64)
    np.cumsum(per_list, out=first_item[1:])
    first_arg = np.zeros(len(names) + 1, np.int64)
    np.cumsum(count, out=first_arg[1:])
    ok = np.ones(n, bool)
    ok[list_of[~_ARITY_OK[code, np.minimum(count, 7)]]] = False   # a bad argument count
    finite = np.isfinite(nums)
    if not finite.all():   # past 1.8e308: parse_transform's own reader decides
        item_of = np.repeat(np.arange(len(names)), count)
        ok[list_of[item_of[~finite]]] = False
    m = _matrices(nums, code, count, first_arg[:-1], names)
    a, d = np.ones(n), np.ones(n)   # every list starts from the identity
    b, c, e, f = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    # a product that overflows (inf * 0) is a list the finite check below discards
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(int(per_list.max())):
            sel = np.flatnonzero(per_list > k)
            ma, mb, mc, md, me, mf = m[first_item[sel] + k].T
            sa, sb, sc, sd, se, sf = a[sel], b[sel], c[sel], d[sel], e[sel], f[sel]
            # Affine.__matmul__'s arithmetic, result @ item, on every selected list at once
            a[sel], b[sel] = sa * ma + sc * mb, sb * ma + sd * mb
            c[sel], d[sel] = sa * mc + sc * md, sb * mc + sd * md
            e[sel], f[sel] = sa * me + sc * mf + se, sb * me + sd * mf + sf
    rows = np.stack((a, b, c, d, e, f), axis=1)
    ok &= np.isfinite(rows).all(axis=1)
    # tuple.__new__ is what Affine's own __new__ calls, without its Python frame
    made = list(map(tuple.__new__, repeat(Affine), rows.tolist()))
    return made if ok.all() else [a if good else None for a, good in zip(made, ok.tolist())]


def _matrices(nums, code, count, first_arg, names) -> np.ndarray:
    """Each item's matrix as (a, b, c, d, e, f) rows, as transform._plain_transform makes
    it (numbers that are not finite give rows that the caller discards)."""
    m = np.zeros((len(code), 6))
    x = nums[first_arg]   # every item has an argument, so nums is not empty
    y = nums[np.minimum(first_arg + 1, len(nums) - 1)]   # the second where there is one
    two = count == 2
    t = code == _TRANSLATE
    m[t, 0] = m[t, 3] = 1.0
    m[t, 4] = x[t]
    m[t, 5] = np.where(two[t], y[t], 0.0)
    s = code == _SCALE
    m[s, 0] = x[s]
    m[s, 3] = np.where(two[s], y[s], x[s])
    r = np.flatnonzero((code == _ROTATE) & (count == 1) & np.isfinite(x))
    # math's radians, cos and sin, one angle at a time, as _plain_transform takes them
    # (numpy's vector cosine may round differently)
    rad = list(map(math.radians, x[r].tolist()))
    cs, sn = np.array(list(map(math.cos, rad))), np.array(list(map(math.sin, rad)))
    m[r, 0], m[r, 1], m[r, 2], m[r, 3] = cs, sn, -sn, cs
    for i in np.flatnonzero(~(t | s) & ((code != _ROTATE) | (count != 1))).tolist():
        args = nums[first_arg[i]:first_arg[i] + count[i]].tolist()
        if all(map(math.isfinite, args)) and _ARITY_OK[code[i], min(count[i], 7)]:
            m[i] = item_affine(names[i], args)   # else the caller has marked the list unread
    return m
