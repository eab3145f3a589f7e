"""Directory mode's throughput on small icons, against a loop of resvg's CLI and Dask.

Input: `--files N` icons (default 2,000) made by copying the project's svg/ and the seed SVGs
(../shared/seed-svg) of at most ICON_BYTES round-robin into folders of 100, each rendered at `--width` px (default
64: an icon). Output (stdout): `cat /proc/loadavg` before, then per configuration its wall
time, files per second, CPU seconds (user + sys of the command and every process it waited
for: on a machine shared with other work, the wall time measures the share it got as much as
the work), failures, and the ratios within this run:
- resvg: a shell loop that starts `resvg -w W in out` once per file (what the issue times);
- tilerast 1w / 2w: `tilerast render DIR -o OUT --width W --workers K --quiet`, the whole
  command (start-up, pool, every file, PNGs written);
- dask local:2 cli: the same with `--dask local:2` (a LocalCluster started by the command);
- dask local:2 api: `render_many` on the LocalCluster that `--dask local:2` starts
  (frontend.dask_render.connect), started beforehand (the batch alone).

    python bench/batch_throughput.py [--files 2000] [--width 64]
"""
from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT.parent / "shared" / "seed-svg"


# Icons are small files: the seed set's 1.4 MB pages of 20,000 rects (basic/test1.svg) and
# its 220 KB illustrations are left out (101 of the 116 files are kept).
ICON_BYTES = 64 * 1024


def make_icons(folder: Path, count: int) -> list[Path]:
    sources = [f for f in sorted((ROOT / "svg").rglob("*.svg")) + sorted(SEED.rglob("*.svg"))
               if f.stat().st_size <= ICON_BYTES]
    out = []
    for i in range(count):
        dst = folder / f"set{i // 100:02d}" / f"{i:05d}_{sources[i % len(sources)].name}"
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(sources[i % len(sources)], dst)
        out.append(dst)
    return out


_cpu: list = []   # CPU seconds (user + sys) of the last command and all it waited for


def _timed(cmd, **kw) -> tuple[float, subprocess.CompletedProcess]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    dt = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    _cpu[:] = [after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime]
    return dt, r


def resvg_loop(files: list[Path], out: Path, width: int) -> tuple[float, int]:
    out.mkdir(parents=True)
    listing = out / "list.txt"
    listing.write_text("".join(f"{f} {out / (f.stem + '.png')}\n" for f in files))
    script = f'fail=0; while read i o; do resvg -w {width} "$i" "$o" 2>/dev/null || ' \
             f'fail=$((fail+1)); done < {listing}; echo $fail'
    dt, r = _timed(["bash", "-c", script])
    return dt, int(r.stdout.strip() or 0), _cpu[0]


def tilerast_cli(icons: Path, out: Path, width: int, extra: list[str]) -> tuple[float, int]:
    dt, r = _timed([sys.executable, "-m", "frontend.cli", "render", str(icons), "-o", str(out),
                    "--width", str(width)] + extra)
    failed = sum(1 for line in r.stderr.splitlines() if line.startswith("tilerast: error:"))
    if r.returncode not in (0, 1):
        raise SystemExit(f"tilerast failed: {r.stderr.strip()}")
    return dt, failed, _cpu[0]


def dask_api(files: list[Path], icons: Path, out: Path, width: int) -> tuple[float, int]:
    from frontend.batch import Options
    from frontend.dask_render import connect, render_many
    from tilerast.render import RenderSettings
    with connect("local:2") as client:   # the LocalCluster `--dask local:2` starts
        client.wait_for_workers(2)
        opts = Options(RenderSettings(workers=1), width=width)
        render_many(files[:50], out / "warm", client, opts, root=icons)   # kernels in
        t0 = time.perf_counter()
        s = render_many(files, out / "run", client, opts, root=icons)
        return time.perf_counter() - t0, len(s.failed), None   # workers' CPU: not ours


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--files", type=int, default=2000)
    ap.add_argument("--width", type=int, default=64)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="tilerast-icons-") as tmp:
        tmp = Path(tmp)
        files = make_icons(tmp / "icons", a.files)
        print(time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "loadavg before:",
              open("/proc/loadavg").read().strip())
        # a warm run on the first folder of 100 loads the kernels into the cache (the files
        # are in the page cache: just written)
        tilerast_cli(tmp / "icons" / "set00", tmp / "warm", a.width,
                     ["--workers", "2", "--quiet"])
        rows = {}
        rows["resvg loop"] = resvg_loop(files, tmp / "resvg", a.width)
        rows["tilerast 1w"] = tilerast_cli(tmp / "icons", tmp / "t1", a.width,
                                           ["--workers", "1", "--quiet"])
        rows["tilerast 2w"] = tilerast_cli(tmp / "icons", tmp / "t2", a.width,
                                           ["--workers", "2", "--quiet"])
        rows["dask local:2 cli"] = tilerast_cli(tmp / "icons", tmp / "d", a.width,
                                                ["--dask", "local:2", "--quiet"])
        rows["dask local:2 api"] = dask_api(files, tmp / "icons", tmp / "da", a.width)
        print(time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "loadavg after:",
              open("/proc/loadavg").read().strip())
    print(f"\n{a.files} icons at {a.width} px wide\n")
    print("| configuration | wall s | files/s | CPU s | CPU ms a file | failed "
          "| this wall / resvg loop wall | this wall / tilerast 2w wall |")
    print("|---|---|---|---|---|---|---|---|")
    base, two = rows["resvg loop"][0], rows["tilerast 2w"][0]
    for name, (dt, failed, cpu) in rows.items():
        per = "-" if cpu is None else f"{cpu / a.files * 1e3:.1f}"
        cpu = "-" if cpu is None else f"{cpu:.2f}"
        print(f"| {name} | {dt:.2f} | {a.files / dt:.0f} | {cpu} | {per} | {failed} "
              f"| {dt / base:.2f} | {dt / two:.2f} |")


if __name__ == "__main__":
    os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
    sys.path.insert(0, str(ROOT))
    main()
