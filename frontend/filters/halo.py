"""How far a filter's output pixels look into its input: the halo its pre-pass needs.

Input: the group's Filters and the user -> device affine. Output: `filter_halo(...)` ->
a distance in whole device pixels such that the filtered pixels on the canvas depend
only on source pixels within that distance of the canvas, or None when no such bound
exists (feTile repeats a piece of its input anywhere). The chain's halos add up: each
primitive may look that far into a result that already looked as far into its own input.
"""
from __future__ import annotations

import math

from .blur import device_sigmas, plan, reach

# A displacement can move a pixel by half its scale; lighting reads the 3 x 3 neighbours.
_ONE_PIXEL = ("diffuse", "specular")


def blur_reach(sx: float, sy: float, ts) -> int:
    sig = device_sigmas(sx, sy, ts)
    if sig is None:
        return 0
    box = plan(*sig).box
    return max(reach(sig[0], box), reach(sig[1], box)) + 1


def primitive_halo(kind: str, params: dict, ts) -> int | None:
    scale = max(math.hypot(ts.a, ts.c), math.hypot(ts.b, ts.d))
    if kind == "tile" or (kind == "turbulence" and params["stitch"]):
        return None   # a repeat of, or noise stitched to, the whole region
    if kind == "blur":
        return blur_reach(params["sx"], params["sy"], ts)
    if kind in ("offset", "drop_shadow"):
        reach = int(math.ceil(max(abs(params["dx"]), abs(params["dy"])) * scale)) + 1
        if kind == "drop_shadow":
            reach += blur_reach(params["sx"], params["sy"], ts)
        return reach
    if kind == "morphology":
        return int(math.ceil(max(params["rx"], params["ry"]) * scale)) + 1
    if kind == "convolve":
        return max(params["order_x"], params["order_y"]) + 1
    if kind == "displacement":
        return int(math.ceil(abs(params["scale"]) * scale / 2.0)) + 1
    if kind in _ONE_PIXEL:
        return 1
    return 0


def filter_halo(filters, ts) -> int | None:
    total = 0
    for f in filters:
        for p in f.primitives:
            h = primitive_halo(p.kind, p.params, ts)
            if h is None:
                return None
            total += h
    return total
