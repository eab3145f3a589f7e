"""The compile profile: which kernels numba compiles, for which signatures, and how long each
takes, on an empty kernel cache.

Input: `python bench/compile_profile.py scene FILE.svg [--size 256]` (one first render, as
`tilerast render FILE.svg -o OUT.png --width SIZE --height SIZE` makes it) or
`python bench/compile_profile.py full` (what the test suite's kernel warm-up compiles:
tests/conftest.py kernel_cache, the compile corpus rendered once and a tile pool started).
Run it with NUMBA_CACHE_DIR set to an empty folder (and TILERAST_BACKGROUND_COMPILE=0, or a
scene's first render starts `tilerast compile` in the background, which competes for the CPUs). Output: one JSON line on stdout,
{"wall": s, "cpu": s, "numba_import": s, "compiles": [[kernel, signature, inclusive s,
exclusive s, exclusive s in LLVM (with --llvm, else 0)], ...]}, and with --table a table of
the slowest compiles on stderr. A kernel's version for calls from other kernels (without the
wrappers for Python: tilerast.jit) is named with the suffix `__in_kernels`. Compile times are
CPU seconds of the compiling thread (time.thread_time): on a loaded machine wall
time measures the neighbours too.

How: numba.core.event's "numba:compile" event brackets each compile of a dispatcher for one
signature, a callee's compile nested inside its caller's; a compile's exclusive time is its
own minus its callees'. Disk-cache loads are not compiles and do not appear.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from collections import defaultdict


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=("scene", "full"))
    ap.add_argument("svg", nargs="?")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--llvm", action="store_true",
                    help="also time what each compile spends in LLVM (costs ~5 %% more)")
    ap.add_argument("--passes", action="store_true",
                    help="also sum the CPU s of each of numba's compiler passes, exclusive of "
                         "the callees compiled inside them and of LLVM (implies --llvm)")
    args = ap.parse_args()
    args.llvm = args.llvm or args.passes
    t0 = time.perf_counter()
    c0 = time.process_time()
    os.environ.setdefault("TILERAST_AOT", "0")   # numba's JIT, whatever the cache holds
    import numba   # noqa: F401   (tilerast.jit imports it too; timed apart)
    import numba.core.event as ev
    t_import = time.perf_counter() - t0

    compiles, stack = [], []

    llvm = [0, 0.0]   # the LLVM lock's nesting depth, when it was taken
    # the passes running now, innermost last: [pass name, start, CPU s of what ran inside it
    # and is counted elsewhere (callees' compiles, LLVM)]
    passes: list = []
    by_pass: dict = defaultdict(float)

    def inside_pass(took):   # took CPU s, counted elsewhere, ran inside the innermost pass
        if passes and passes[-1] is not None:
            passes[-1][2] += took

    class PassListener(ev.Listener):
        def on_start(self, event):
            passes.append([event.data["name"].split(" [")[0], time.thread_time(), 0.0])

        def on_end(self, event):
            name, start, elsewhere = passes.pop()
            took = time.thread_time() - start
            by_pass[name] += took - elsewhere
            inside_pass(took)

    class Listener(ev.Listener):
        def on_start(self, event):
            stack.append([time.thread_time(), 0.0, 0.0])
            passes.append(None)   # a callee's passes are not its caller's

        def on_end(self, event):
            start, children, in_llvm = stack.pop()
            passes.pop()
            took = time.thread_time() - start
            if stack:
                stack[-1][1] += took
            inside_pass(took)
            d = event.data["dispatcher"]
            name = f"{d.py_func.__module__}.{d.py_func.__qualname__}"
            sig = "(" + ", ".join(map(str, event.data["args"])) + ")"
            compiles.append([name, sig, round(took, 3), round(took - children, 3),
                             round(in_llvm, 3)])

    class LLVMListener(ev.Listener):
        # llvmlite takes its lock around every call into LLVM (parsing IR, the optimisation
        # passes, machine code): the time held, outside Python's typing and lowering
        def on_start(self, event):
            if llvm[0] == 0:
                llvm[1] = time.thread_time()
            llvm[0] += 1

        def on_end(self, event):
            llvm[0] -= 1
            if llvm[0] == 0:
                took = time.thread_time() - llvm[1]
                by_pass["LLVM (all of it, inside any pass)"] += took
                if stack:
                    stack[-1][2] += took
                inside_pass(took)

    ev.register("numba:compile", Listener())
    if args.llvm:
        ev.register("numba:llvm_lock", LLVMListener())
    if args.passes:
        ev.register("numba:run_pass", PassListener())
    if args.what == "scene":
        from frontend.cli import main as cli
        with tempfile.TemporaryDirectory() as tmp:
            rc = cli(["render", args.svg, "-o", os.path.join(tmp, "out.png"),
                      "--width", str(args.size), "--height", str(args.size)])
        if rc:
            return rc
    else:
        sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
        import tests.conftest as conftest
        conftest.kernel_cache.__wrapped__()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    print(json.dumps({"wall": round(wall, 2), "cpu": round(cpu, 2),
                      "numba_import": round(t_import, 2), "compiles": compiles,
                      "passes": {k: round(v, 3) for k, v in by_pass.items()}}))
    if args.table:
        per = defaultdict(lambda: [0, 0.0, 0.0])
        for name, _, _, excl, in_llvm in compiles:
            per[name][0] += 1
            per[name][1] += excl
            per[name][2] += in_llvm
        total = sum(c[3] for c in compiles)
        total_llvm = sum(c[4] for c in compiles)
        # the tile kernel's compiles, each with its whole call tree (one per variant drawn)
        tree = sum(c[2] for c in compiles if c[0].startswith("tilerast.tile.raster_tiles"))
        print(f"wall {wall:.1f} s, CPU {cpu:.1f} s, {len(compiles)} compiles of "
              f"{len(per)} kernels, {total:.1f} CPU s compiling ({total_llvm:.1f} in LLVM), "
              f"{tree:.1f} of them the tile kernel's tree", file=sys.stderr)
        for name, (n, s, s_llvm) in sorted(per.items(), key=lambda kv: -kv[1][1])[:40]:
            print(f"{s:7.2f} s ({s_llvm:6.2f} LLVM) {n:3d}x {name}", file=sys.stderr)
        for name, s in sorted(by_pass.items(), key=lambda kv: -kv[1])[:15]:
            print(f"{s:7.2f} s  pass {name}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
