"""Directory mode on small icons against resvg's CLI in a loop (pytest-benchmark, not in the
test run; bench/batch_throughput.py is the same comparison on 2,000 icons, with Dask).

Input: ICONS icons made as batch_throughput.make_icons makes them (svg/ and the seed SVGs of
at most 64 KiB, round-robin), rendered 64 px wide. Output: per configuration the wall time
of a whole batch: `tilerast render DIR -o OUT --workers K --quiet` as a process (start-up,
pool, files, PNGs), and a shell loop starting `resvg -w 64` once per file; the files per
second are ICONS / time.

    python -m pytest bench/test_bench_batch.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from batch_throughput import make_icons

ICONS = 300
ROUNDS = 3


@pytest.fixture(scope="module")
def icons(tmp_path_factory):
    folder = tmp_path_factory.mktemp("icons")
    files = make_icons(folder, ICONS)
    # warm: the kernels in numba's cache, the files in the page cache
    subprocess.run([sys.executable, "-m", "frontend.cli", "render", str(folder), "-o",
                    str(folder.parent / "warm"), "--width", "64", "--quiet"], check=True)
    return folder, files


@pytest.mark.parametrize("workers", [1, 2])
def test_directory_mode(benchmark, icons, tmp_path, workers):
    folder, _ = icons
    out = tmp_path / "out"

    def run():
        shutil.rmtree(out, ignore_errors=True)
        subprocess.run([sys.executable, "-m", "frontend.cli", "render", str(folder), "-o",
                        str(out), "--width", "64", "--workers", str(workers), "--quiet"],
                       check=True)

    benchmark.pedantic(run, rounds=ROUNDS, iterations=1)
    benchmark.extra_info["files"] = ICONS


@pytest.mark.skipif(shutil.which("resvg") is None, reason="resvg's CLI (pip install resvg-cli)")
def test_resvg_cli_loop(benchmark, icons, tmp_path):
    _, files = icons
    listing = tmp_path / "list.txt"
    listing.write_text("".join(f"{f} {tmp_path / (f.stem + '.png')}\n" for f in files))
    script = f'while read i o; do resvg -w 64 "$i" "$o" 2>/dev/null; done < {listing}'
    benchmark.pedantic(lambda: subprocess.run(["bash", "-c", script]), rounds=ROUNDS,
                       iterations=1)
    benchmark.extra_info["files"] = ICONS
