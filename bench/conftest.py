"""pytest set-up for the benchmarks: `python -m pytest bench/` runs them; the default run
(`python -m pytest` from the repository root, testpaths = tests) never collects them.

Fixtures: `pools` gives one persistent TilePool per worker count, its workers forked up
front (after the kernels are loaded, as a running viewer's or batch's pool is), `stage_record` attaches a per-stage split to
the pytest-benchmark entry (extra_info), so `--benchmark-json` carries it to bench/report.py.
"""
from __future__ import annotations

import os
import statistics
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
# a benchmark times the kernels as the cache holds them: no compile in the background meanwhile
os.environ.setdefault("TILERAST_BACKGROUND_COMPILE", "0")

from staged import BENCH_SCENES  # noqa: E402


def pytest_collection_modifyitems(config, items):
    if not BENCH_SCENES.exists():
        skip = pytest.mark.skip(reason=f"{BENCH_SCENES} is absent (../shared beside the project)")
        for item in items:
            if "bench_scene" in item.fixturenames:
                item.add_marker(skip)


@pytest.fixture(scope="session")
def pools():
    from tilerast.pool import TilePool
    made: dict = {}

    def get(workers: int):
        if workers <= 1:
            return None
        if workers not in made:
            made[workers] = TilePool(workers).start()
        return made[workers]

    yield get
    for p in made.values():
        p.close()


@pytest.fixture
def stage_record(benchmark):
    """Collect one stage dict per round; store the medians in the benchmark's extra_info."""
    rounds: list = []

    def add(timings: dict):
        rounds.append(timings)

    yield add
    if rounds:
        for k in rounds[0]:
            benchmark.extra_info[k] = statistics.median(r[k] for r in rounds if k in r)
        benchmark.extra_info["cpus"] = os.cpu_count()
