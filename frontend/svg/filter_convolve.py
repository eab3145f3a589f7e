"""feConvolveMatrix's attributes, with usvg's rules (crates/usvg/src/parser/filter.rs).

Input: the <feConvolveMatrix> element. Output: `convolve_params(fe)` -> the params of a
"convolve" primitive (frontend/filters/morphology.py reads them), or None when the
primitive is malformed (the caller then uses a transparent flood, as usvg does).

order: one or two numbers, truncated to integers, both > 0, else 3 x 3; kernelMatrix must
hold order_x · order_y numbers; the divisor defaults to the kernel's sum (rounded to 1e-6,
1 when that is 0) and may not be 0; targetX / targetY default to floor(order / 2) and
must lie inside the kernel; edgeMode defaults to duplicate.
"""
from __future__ import annotations

import math

from .units import parse_number, parse_number_list


def convolve_params(fe) -> dict | None:
    ox = oy = 3
    order = parse_number_list(fe.get("order"))
    if order:
        x = int(order[0])
        y = int(order[1]) if len(order) > 1 else x
        if x > 0 and y > 0:
            ox, oy = x, y
    matrix = parse_number_list(fe.get("kernelMatrix")) or []
    if len(matrix) != ox * oy:
        return None
    total = round(sum(matrix) * 1e6) / 1e6
    if abs(total) < 1e-12:
        total = 1.0
    divisor = parse_number(fe.get("divisor"))
    divisor = total if divisor is None else divisor
    if abs(divisor) < 1e-12:
        return None

    def target(name, order):
        v = parse_number(fe.get(name))
        t = int(math.floor(order / 2.0)) if v is None else int(v)
        return t if 0 <= t < order else None
    tx, ty = target("targetX", ox), target("targetY", oy)
    if tx is None or ty is None:
        return None
    edge = (fe.get("edgeMode") or "duplicate").strip()
    return {"order_x": ox, "order_y": oy, "matrix": tuple(matrix), "divisor": divisor,
            "bias": parse_number(fe.get("bias")) or 0.0, "target_x": tx, "target_y": ty,
            "edge_mode": edge if edge in ("none", "wrap") else "duplicate",
            "preserve_alpha": (fe.get("preserveAlpha") or "false") == "true"}
