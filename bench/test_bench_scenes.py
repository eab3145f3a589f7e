"""Scaling benchmarks on ../shared/bench-scenes and the seed illustrations, peers beside them.

Run: `python -m pytest bench/test_bench_scenes.py --benchmark-json=bench/out.json` then
`python bench/report.py bench/out.json` for the tables of bench/RESULTS.md. Every entry carries
the per-stage split (parse, flatten, setup, bin, raster, encode; render = flatten + setup +
bin + raster) in extra_info, medians over the rounds. The matrices:
- scaling: every scene x {1024, 4096} x workers {1, 2, every core} at 4x4 samples, 64 px tiles;
- sample rates 1, 2, 4, 8 and tile sizes 32, 64, 128 on chosen scenes;
- peers: each installed peer (bench/peers.py) on every scene and size, in the same run.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from peers import PEERS, peer_draws
from staged import BENCH_SCENES, SEED_SVG, staged_render

SCENES = ["a_rect", "b_tris10k", "c_strokes2k", "d_image8x", "e_xform", "f_tigerlike"]
SIZES = [1024, 4096]
WORKERS = sorted({1, 2, os.cpu_count() or 1})
ROUNDS = 3   # medians of 3: this 2-core machine is shared and noisy


@pytest.fixture
def bench_scene():
    return BENCH_SCENES


def _run(benchmark, stage_record, fn):
    def once():
        stage_record(fn())
    benchmark.pedantic(once, rounds=ROUNDS, iterations=1, warmup_rounds=1)


@pytest.mark.parametrize("workers", WORKERS)
@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("scene", SCENES)
def test_scaling(benchmark, stage_record, pools, bench_scene, scene, size, workers):
    benchmark.group = f"{scene}@{size}"
    svg = bench_scene / f"{scene}.svg"
    _run(benchmark, stage_record, lambda: staged_render(svg, size, 4, 64, pools(workers))[1])


@pytest.mark.parametrize("n", [1, 2, 4, 8])
@pytest.mark.parametrize("scene", ["b_tris10k", "f_tigerlike"])
def test_sample_rate(benchmark, stage_record, pools, bench_scene, scene, n):
    benchmark.group = f"sample-rate {scene}@1024"
    svg = bench_scene / f"{scene}.svg"
    _run(benchmark, stage_record, lambda: staged_render(svg, 1024, n, 64, pools(2))[1])


@pytest.mark.parametrize("tile", [32, 64, 128])
@pytest.mark.parametrize("scene", ["b_tris10k", "c_strokes2k"])
def test_tile_size(benchmark, stage_record, pools, bench_scene, scene, tile):
    benchmark.group = f"tile-size {scene}@4096"
    svg = bench_scene / f"{scene}.svg"
    _run(benchmark, stage_record, lambda: staged_render(svg, 4096, 4, tile, pools(2))[1])


SEEDS = sorted(SEED_SVG.glob("*/illustration/*.svg")) if SEED_SVG.exists() else []


@pytest.mark.skipif(not SEEDS, reason=f"{SEED_SVG} is absent")
@pytest.mark.parametrize("svg", SEEDS, ids=lambda p: f"{p.parent.parent.name}/{p.stem}")
def test_seed_illustration(benchmark, stage_record, pools, svg):
    from frontend.svg import load_scene
    benchmark.group = "seed illustrations, own size, 2 workers"
    size = int(max(load_scene(svg).width, load_scene(svg).height))
    _run(benchmark, stage_record, lambda: staged_render(svg, size, 4, 64, pools(2))[1])


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("peer", sorted(PEERS))
def test_peer(benchmark, stage_record, bench_scene, peer, scene, size):
    svg = Path(bench_scene / f"{scene}.svg")
    if not peer_draws(peer, svg):
        pytest.skip(f"{peer} cannot draw {scene} (polygon fills only)")
    benchmark.group = f"{scene}@{size}"
    _run(benchmark, stage_record, lambda: {"render": PEERS[peer](svg, size).seconds})
