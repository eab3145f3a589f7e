"""Obviously correct (slow, loop-based) twins of the geometry stage, for the tests.

- `bezier_point`: de Casteljau, any degree.
- `distance_to_polyline`: brute force over all segments.
- `fan_orientation`: twice the signed area of each triangle.
- `crossing_winding`: the winding number of closed polygons by signed ray crossings.
- `triangle_winding` / `triangle_covered`: what the backend computes from triangles: the
  signed sum of strict insideness (fill), or whether any triangle contains the point (stroke).
- `stroke_primitives`: the SVG 2 stroke area written out piece by piece as convex regions
  (half-planes, optionally intersected with a disk), straight from the spec's definitions;
  `stroke_depth` / `stroke_gap` give how deep a point lies inside the union (a lower bound)
  and how far outside it (a lower bound), so both test directions stay sound.
"""
from __future__ import annotations

import math

import numpy as np

from frontend.scene import LineCap, LineJoin


def bezier_point(ctrl, t):
    """Points at parameters t (scalar or (s,)) by repeated linear interpolation."""
    t = np.asarray(t, float)[..., None]
    pts = [np.asarray(p, float) for p in ctrl]
    while len(pts) > 1:
        pts = [(1 - t) * p + t * q for p, q in zip(pts[:-1], pts[1:])]
    return pts[0]


def distance_to_polyline(q, poly, chunk=256):
    """(s,) distances from points q (s, 2) to the polyline poly (n, 2), all segments at once."""
    q = np.asarray(q, float).reshape(-1, 2)
    poly = np.asarray(poly, float).reshape(-1, 2)
    a, ab = poly[:-1], np.diff(poly, axis=0)
    ll = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    out = np.linalg.norm(q - poly[0], axis=1)
    for i in range(0, len(q), chunk):
        p = q[i:i + chunk, None, :]
        t = np.clip(np.einsum("sij,ij->si", p - a, ab) / ll, 0.0, 1.0)
        d = np.linalg.norm(p - (a + t[..., None] * ab), axis=2)
        if d.shape[1]:
            out[i:i + chunk] = np.minimum(out[i:i + chunk], d.min(axis=1))
    return out


def fan_orientation(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Twice the signed area of each triangle: > 0 counter-clockwise in y-up axes."""
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    ab, ac = b - a, c - a
    return ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0]


def crossing_winding(polygons, q, chunk=16):
    """Winding number at points q of a set of closed polygons (each (n, 2)): +1 for every
    edge crossing the rightward ray upwards with q on its left, -1 downwards with q right."""
    q = np.asarray(q, float).reshape(-1, 2)
    w = np.zeros(len(q), np.int64)
    for poly in polygons:
        poly = np.asarray(poly, float)
        if len(poly) < 3:
            continue
        a, b = poly, np.roll(poly, -1, axis=0)
        for i in range(0, len(q), chunk):
            x, y = q[i:i + chunk, 0:1], q[i:i + chunk, 1:2]
            side = (b[:, 0] - a[:, 0]) * (y - a[:, 1]) - (b[:, 1] - a[:, 1]) * (x - a[:, 0])
            up = (a[:, 1] <= y) & (b[:, 1] > y) & (side > 0)
            down = (a[:, 1] > y) & (b[:, 1] <= y) & (side < 0)
            w[i:i + chunk] += up.sum(axis=1) - down.sum(axis=1)
    return w


def _edge_distances(points, tris, q):
    """(s, m, 3) signed distances of q to each triangle's edge lines, > 0 inside, and the
    (m,) orientation signs. A zero-area triangle gets -inf (it contains nothing)."""
    a, b, c = (points[tris[:, i]] for i in range(3))
    area = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    s = np.sign(area)
    out = []
    for p0, p1 in ((a, b), (b, c), (c, a)):
        e = p1 - p0
        length = np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-300)
        f = e[:, 0] * (q[:, None, 1] - p0[:, 1]) - e[:, 1] * (q[:, None, 0] - p0[:, 0])
        out.append(np.where(s == 0, -np.inf, f * s / length))
    return np.stack(out, axis=-1), s


def triangle_winding(points, tris, q, eps=1e-9, chunk=8):
    """What the backend sums for a fill: over triangles, sign(orientation) * [q inside].
    Also says where q lies within eps of a triangle's boundary (a tie the test must skip)."""
    q = np.asarray(q, float).reshape(-1, 2)
    w = np.zeros(len(q), np.int64)
    tie = np.zeros(len(q), bool)
    for i in range(0, len(q), chunk):
        d, s = _edge_distances(points, tris, q[i:i + chunk])
        lo = d.min(axis=-1)
        w[i:i + chunk] = ((lo > 0) * s).sum(axis=1)
        tie[i:i + chunk] = (np.abs(lo) < eps).any(axis=1)
    return w, tie


def triangle_covered(points, tris, q, chunk=8):
    """What the backend does for a stroke: is q in (or on) at least one triangle?"""
    q = np.asarray(q, float).reshape(-1, 2)
    out = np.zeros(len(q), bool)
    for i in range(0, len(q), chunk):
        d, _ = _edge_distances(points, tris, q[i:i + chunk])
        out[i:i + chunk] = (d.min(axis=-1) >= 0).any(axis=1)
    return out


class Region:
    """Convex: the points x with n_i . x <= c_i for all i, and |x - centre| <= r if a disk."""

    def __init__(self, halfplanes=(), disk=None):
        self.halfplanes = [(np.asarray(n, float) / np.linalg.norm(n), c / np.linalg.norm(n))
                           for n, c in halfplanes]
        self.disk = disk

    @staticmethod
    def polygon(verts):
        verts = [np.asarray(v, float) for v in verts]
        area = sum(a[0] * b[1] - a[1] * b[0] for a, b in zip(verts, verts[1:] + verts[:1]))
        if area < 0:
            verts = verts[::-1]
        hp = []
        for a, b in zip(verts, verts[1:] + verts[:1]):
            if np.linalg.norm(b - a) > 0:
                n = np.array([b[1] - a[1], a[0] - b[0]])      # outward for counter-clockwise
                hp.append((n, n @ a))
        return Region(hp)

    def depth(self, q):
        d = np.full(len(q), np.inf)
        for n, c in self.halfplanes:
            d = np.minimum(d, c - q @ n)
        if self.disk is not None:
            centre, r = self.disk
            d = np.minimum(d, r - np.linalg.norm(q - centre, axis=1))
        return d

    def gap(self, q):
        d = np.full(len(q), -np.inf)
        for n, c in self.halfplanes:
            d = np.maximum(d, q @ n - c)
        if self.disk is not None:
            centre, r = self.disk
            d = np.maximum(d, np.linalg.norm(q - centre, axis=1) - r)
        return d


def _unit(v):
    return v / np.linalg.norm(v)


def _halfplane_through(p, outward):
    outward = np.asarray(outward, float)
    return outward, outward @ p


def stroke_primitives(poly, closed, width, cap, join, miter_limit):
    """The SVG stroke of one polyline (no consecutive duplicates) as a list of Regions."""
    P = [np.asarray(p, float) for p in poly]
    h = width / 2.0
    out = []
    if len(P) == 1:
        c = P[0]
        if cap == LineCap.ROUND:
            out.append(Region(disk=(c, h)))
        elif cap == LineCap.SQUARE:
            out.append(Region.polygon([c + (-h, -h), c + (h, -h), c + (h, h), c + (-h, h)]))
        return out
    segs = list(zip(P[:-1], P[1:])) + ([(P[-1], P[0])] if closed else [])
    for a, b in segs:
        n = _unit(np.array([a[1] - b[1], b[0] - a[0]])) * h
        out.append(Region.polygon([a + n, b + n, b - n, a - n]))
    pairs = list(zip(segs[:-1], segs[1:])) + ([(segs[-1], segs[0])] if closed else [])
    for (a, v), (_, b) in pairs:
        d0, d1 = _unit(v - a), _unit(b - v)
        turn = math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0 @ d1)
        if turn == 0:
            continue
        rot = -1 if turn > 0 else 1                      # outer side
        o0 = np.array([-d0[1], d0[0]]) * h * rot
        o1 = np.array([-d1[1], d1[0]]) * h * rot
        interior = math.pi - abs(turn)
        if join == LineJoin.ROUND:
            # sector: the disk, on the far side of both radii lines as seen from the inside
            hp = [_halfplane_through(v, -d0), _halfplane_through(v, d1)]
            out.append(Region(hp, disk=(v, h)))
            continue
        miter_ok = interior > 0 and 1.0 / math.sin(interior / 2) <= miter_limit
        if join == LineJoin.BEVEL or (join == LineJoin.MITER and not miter_ok):
            out.append(Region.polygon([v, v + o0, v + o1]))
            continue
        bis = _unit(d0 - d1)
        if interior > 0:
            # offset lines v + o0 + s d0 and v + o1 - t d1 meet at the tip
            s, _ = np.linalg.solve(np.stack([d0, d1], axis=1), o1 - o0)
            tip = v + o0 + s * d0
            region = Region.polygon([v, v + o0, tip, v + o1])
        else:                                            # a reversal: an endless miter
            region = Region([_halfplane_through(v, -d0), _halfplane_through(v + o0, o0),
                             _halfplane_through(v - o0, -o0)])
        if join == LineJoin.MITER_CLIP:
            region.halfplanes.append((bis, bis @ v + miter_limit * h))
        out.append(region)
    if not closed:
        for end, e in ((P[0], _unit(P[0] - P[1])), (P[-1], _unit(P[-1] - P[-2]))):
            n = np.array([-e[1], e[0]]) * h
            if cap == LineCap.SQUARE:
                out.append(Region.polygon([end + n, end + n + e * h, end - n + e * h, end - n]))
            elif cap == LineCap.ROUND:
                out.append(Region([_halfplane_through(end, -e)], disk=(end, h)))
    return out


def stroke_depth(regions, q):
    q = np.asarray(q, float).reshape(-1, 2)
    return np.max([r.depth(q) for r in regions], axis=0) if regions else np.full(len(q), -np.inf)


def stroke_gap(regions, q):
    q = np.asarray(q, float).reshape(-1, 2)
    return np.min([r.gap(q) for r in regions], axis=0) if regions else np.full(len(q), np.inf)
