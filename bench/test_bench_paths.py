"""Path filling at scale: a 200,000-vertex concave polygon (target: fills in under 2 s,
parse to pixels) and the assignment's 1000-vertex concave polygons (seed basic/test3).

Run with `python -m pytest bench/test_bench_paths.py`; the polygon is generated here: 200,000
vertices on a circle of radius 450 px whose radius alternates by +-3 px, so every other vertex
is a reflex one (edges about 6 px long, as in a dense real outline). A star with 180 px spikes
would instead hold 36 M px of edge, a cost every renderer pays per edge pixel.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from staged import SEED_SVG, staged_render

VERTICES = 200_000


@pytest.fixture(scope="module")
def polygon_svg(tmp_path_factory):
    t = np.arange(VERTICES) * (2 * math.pi / VERTICES)
    r = np.where(np.arange(VERTICES) % 2 == 0, 453.0, 447.0)
    pts = " ".join(f"{512 + a:.2f},{512 + b:.2f}" for a, b in zip(r * np.cos(t), r * np.sin(t)))
    path = tmp_path_factory.mktemp("paths") / "concave200k.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="1024" height="1024">'
                    f'<polygon points="{pts}" fill="#284"/></svg>')
    return path


@pytest.mark.parametrize("workers", [1, 2])
def test_concave_polygon_200k_vertices(benchmark, polygon_svg, pools, stage_record, workers):
    def run():
        r, t = staged_render(polygon_svg, 1024, n=4, pool=pools(workers))
        stage_record(t)
        return r
    r = benchmark.pedantic(run, rounds=3, iterations=1, warmup_rounds=1)
    assert r.image[512, 512, 3] == 255  # the centre is filled


def test_seed_test3_concave_polygons(benchmark, stage_record):
    svg = SEED_SVG / "stanford-cs248/basic/test3.svg"
    if not svg.exists():
        pytest.skip(f"{svg} is absent")

    def run():
        r, t = staged_render(svg, 600, n=4)
        stage_record(t)
        return r
    benchmark.pedantic(run, rounds=5, iterations=1, warmup_rounds=1)
