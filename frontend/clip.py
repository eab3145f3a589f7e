"""Geometric clipping to a convex polygon (a nested <svg> viewport under any transform).

Input: world-space geometry and a convex clip polygon (k, 2) float64, either orientation.
Output: the geometry inside it:
- `clip_polygon(subject, clip)`: Sutherland-Hodgman, the clipped polygon's vertices;
- `clip_triangles(points, tris, clip)`: every triangle clipped and re-fanned, each piece
  keeping the orientation (so the winding sign) of the triangle it came from;
- `clip_segments(seg, clip)`: Cyrus-Beck on (n, 4) segments.
Clipping shapes to the viewport keeps the backend free of clip masks.
"""
from __future__ import annotations

import numpy as np


def _inward_edges(clip: np.ndarray):
    """Edge start points and inward normals of a convex polygon."""
    a = clip
    b = np.roll(clip, -1, axis=0)
    d = b - a
    area = np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])
    normal = np.stack([-d[:, 1], d[:, 0]], axis=1)
    return a, normal if area > 0 else -normal


def clip_polygon(subject: np.ndarray, clip: np.ndarray) -> np.ndarray:
    poly = np.asarray(subject, np.float64)
    for p0, nrm in zip(*_inward_edges(np.asarray(clip, np.float64))):
        if len(poly) == 0:
            break
        dist = (poly - p0) @ nrm
        out = []
        for i in range(len(poly)):
            j = (i + 1) % len(poly)
            if dist[i] >= 0:
                out.append(poly[i])
            if (dist[i] >= 0) != (dist[j] >= 0):
                t = dist[i] / (dist[i] - dist[j])
                out.append(poly[i] + t * (poly[j] - poly[i]))
        poly = np.array(out).reshape(-1, 2)
    return poly


def clip_triangles(points: np.ndarray, tris: np.ndarray, clip: np.ndarray):
    starts, normals = _inward_edges(np.asarray(clip, np.float64))
    corners = points[tris]                                   # (m, 3, 2)
    dist = np.einsum("mvk,ek->mve", corners, normals) - np.einsum("ek,ek->e", starts, normals)
    inside = (dist >= 0).all(axis=(1, 2))
    outside = (dist < 0).all(axis=1).any(axis=1)
    out_pts = [corners[inside].reshape(-1, 2)]
    for t in np.flatnonzero(~inside & ~outside):
        poly = clip_polygon(corners[t], clip)
        if len(poly) >= 3:
            fan = np.stack([np.repeat(poly[:1], len(poly) - 2, axis=0), poly[1:-1], poly[2:]],
                           axis=1)
            out_pts.append(fan.reshape(-1, 2))
    pts = np.concatenate(out_pts)
    return pts, np.arange(len(pts)).reshape(-1, 3)


def clip_segments(seg: np.ndarray, clip: np.ndarray) -> np.ndarray:
    p0, d = seg[:, :2], seg[:, 2:] - seg[:, :2]
    t0 = np.zeros(len(seg))
    t1 = np.ones(len(seg))
    keep = np.ones(len(seg), bool)
    for a, nrm in zip(*_inward_edges(np.asarray(clip, np.float64))):
        num = (p0 - a) @ nrm      # distance of the start, > 0 inside
        den = d @ nrm
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -num / den
        keep &= ~((den == 0) & (num < 0))
        t0 = np.where(den > 0, np.maximum(t0, t), t0)
        t1 = np.where(den < 0, np.minimum(t1, t), t1)
    keep &= t0 <= t1
    out = np.hstack([p0 + t0[:, None] * d, p0 + t1[:, None] * d])
    return out[keep]
