"""The map-like scene of issue 21's benchmark: 5,000 dashed polylines with arrow markers.

Input: a seed. Output: `map_svg(seed)` -> the SVG text: a 1024 x 1024 viewBox of 5,000
random-walk polylines (8 to 16 points), each stroked with a dash pattern of its own, a
filled arrowhead marker (orient=auto) at its end and a dot marker at its start, in a few
colours, with a <style> sheet giving the classes. `python bench/painting_scene.py OUT.svg`
writes it.
"""
from __future__ import annotations

import random
import sys

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd")
DASHES = ("6 3", "4 2 1 2", "10 4", "2 2", "8 3 2 3")


def map_svg(seed: int = 21, count: int = 5000) -> str:
    rng = random.Random(seed)
    out = ['<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1024 1024" '
           'width="1024" height="1024">',
           '<style>' + "".join(".c%d { stroke: %s; stroke-dasharray: %s }" % (i, c, d)
                               for i, (c, d) in enumerate(zip(COLOURS, DASHES)))
           + ' polyline { fill: none; stroke-width: 1.5; marker-end: url(#arrow); '
             'marker-start: url(#dot) }</style>',
           '<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4" '
           'markerHeight="4" orient="auto"><path d="M 0 0 L 10 5 L 0 10 Z" fill="#333"/>'
           '</marker><marker id="dot" viewBox="0 0 10 10" refX="5" refY="5" markerWidth="3" '
           'markerHeight="3"><circle cx="5" cy="5" r="4" fill="#666"/></marker></defs>',
           '<rect width="1024" height="1024" fill="#f4f1ea"/>']
    for i in range(count):
        x, y = rng.uniform(20, 1004), rng.uniform(20, 1004)
        pts = []
        for _ in range(rng.randint(8, 16)):
            pts.append("%.1f,%.1f" % (x, y))
            x = min(max(x + rng.uniform(-30, 30), 0.0), 1024.0)
            y = min(max(y + rng.uniform(-30, 30), 0.0), 1024.0)
        out.append('<polyline class="c%d" points="%s"/>' % (i % len(COLOURS), " ".join(pts)))
    out.append("</svg>")
    return "\n".join(out)


if __name__ == "__main__":
    with open(sys.argv[1], "w") as f:
        f.write(map_svg())
