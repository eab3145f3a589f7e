"""Parsing at scale, the guard against a parser that turns quadratic: a 200,000-point
`points` list, a 50,000-segment path `d`, and 20,000 nested groups from text to pixels.

Run with `python -m pytest bench/test_bench_parse.py`. The inputs are generated here; what
they parse to is tests/svg/test_pathdata.py's and tests/robust/test_numeric.py's to check.
"""
from __future__ import annotations

import numpy as np

from frontend.api import render_svg
from frontend.svg.pathdata import parse_path, parse_points


def test_points_200k(benchmark):
    rng = np.random.default_rng(1)
    text = " ".join("%.3f,%.3f" % tuple(p) for p in rng.uniform(0, 1000, (200_000, 2)))
    pts, err = benchmark.pedantic(parse_points, args=(text,), rounds=5, iterations=1)
    assert err is None and pts.shape == (200_000, 2)


def test_path_50k_segments(benchmark):
    d = "M0 0 " + " ".join("L%d %d" % (i, i % 7) for i in range(50_000))
    path, err = benchmark.pedantic(parse_path, args=(d,), rounds=5, iterations=1)
    assert err is None and len(path.verbs) == 50_001


def test_twenty_thousand_nested_groups(benchmark):
    n = 20_000
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">'
           + '<g transform="translate(0.0001 0)">' * n + '<rect width="20" height="20"/>'
           + "</g>" * n + "</svg>").encode()
    image = benchmark.pedantic(render_svg, args=(svg,), rounds=3, iterations=1,
                               warmup_rounds=1)
    assert image[10, 10, 3] == 255
