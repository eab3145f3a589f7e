"""The whole command's timeline: when each of its processes and threads ran, waited for a
CPU or slept, from exec to exit, with the stages marked on it.

Why: on two cores a third of the command's time was idle (bench/RESULTS.md, "The whole
command's timeline"); the stage split (`--timings`) says how long each stage took, not
which core sat idle meanwhile. This records the scheduler's events (`perf sched record`,
all CPUs, CLOCK_MONOTONIC) around one `tilerast render` and reads them back per thread:
running, runnable (woken or preempted, waiting for a CPU) or asleep.

Input: a scene name of ../shared/bench-scenes (or an .svg path), `--workers` (default 2),
`--bin` (ms per text column, default 20), `--tilerast CMD` (default this interpreter's
`-m frontend.cli`). The command runs as `python bench/timeline.py --child ...`, which
stamps the stages (time.monotonic, the clock perf is told to use) by wrapping the stage
functions, then runs frontend.cli.main as the console script does. Output (stdout): one
text row per thread (parent, its threads, each pool worker) of one character per bin:
'#' running most of the bin, '+' part of it, 'r' runnable but not running (another
process had the CPU), '.' asleep; the stage stamps in ms from exec; and the command's idle
core time: per bin, 2 minus its threads running or runnable (at most 2), summed per stage.
Needs perf and kernel.perf_event_paranoid <= 2 (an unprivileged user's own processes).

    python bench/timeline.py b_tris10k [--workers 2] [--bin 20]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO.parent / "shared" / "bench-scenes"
CORES = 2   # the machine's CPUs: the idle core time is counted against both


def _child(stamp_file: str, argv: list[str]) -> None:
    """Run the CLI with the stage functions wrapped to note their start and end."""
    stamps: list = [("interpreter up", time.monotonic())]
    import frontend.api as api
    import tilerast.png as png
    import tilerast.render as render
    import frontend.cli as cli

    def wrap(mod, name, label):
        fn = getattr(mod, name)

        def stamped(*a, **k):
            stamps.append((label + " start", time.monotonic()))
            try:
                return fn(*a, **k)
            finally:
                stamps.append((label + " end", time.monotonic()))
        setattr(mod, name, stamped)
    wrap(api, "load_scene", "parse")
    wrap(api, "flatten_scene", "flatten")
    wrap(render, "prepare", "setup+bin")
    wrap(png, "write_png", "encode")
    wrap(png, "write_png_atomic", "write")
    from tilerast import pool
    wrap(pool.TilePool, "raster", "pool.raster")
    wrap(pool.TilePool, "_fork", "fork")
    def note(last: str) -> None:
        stamps.append((last, time.monotonic()))
        Path(stamp_file).write_text(json.dumps({"pid": os.getpid(), "stamps": stamps}))
    if hasattr(cli, "_exit_now"):   # a process that ends with main, at once once it is done
        exit_now = cli._exit_now

        def noted_exit(rc):
            note("exit now")
            exit_now(rc)
        cli._exit_now = noted_exit
    stamps.append(("imports done", time.monotonic()))
    sys.argv = ["tilerast"] + argv
    try:
        rc = cli.main()   # as the console script calls it: the process ends with main
    finally:
        note("main returned")
    sys.exit(rc)


_EVENT = re.compile(r"^\s*(\d+)/(\d+)\s+\[\d+\]\s+([\d.]+):\s+sched:(\w+):\s*(.*)$")


def _events(data: str):
    out = subprocess.run(["perf", "script", "-i", data, "-F", "pid,tid,cpu,time,event,trace"],
                         capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        m = _EVENT.match(line)
        if m:
            pid, tid, t, ev, rest = m.groups()
            yield int(pid), int(tid), float(t), ev, dict(re.findall(r"(\w+)=(\S+)", rest))


def _states(data: str, root: int):
    """Per thread of root's tree: the process it belongs to, and [(t0, t1, state)] with
    state 'run' or 'wait' (runnable), from the scheduler's switch, wakeup and fork events."""
    tree = {root: root}   # tid -> its process (the tgid perf reports when it is current)
    spans = defaultdict(list)
    since: dict = {}   # tid -> (t, state) of the state it is in
    for pid, tid, t, ev, f in _events(data):
        if tid in tree:
            tree[tid] = pid
        if ev == "sched_process_fork" and int(f["pid"]) in tree:
            child = int(f["child_pid"])
            tree[child] = child   # until its own first event says whose thread it is
            since[child] = (t, "wait")
        elif ev in ("sched_waking", "sched_wakeup", "sched_wakeup_new"):
            w = int(f["pid"])
            if w in tree and (w not in since or since[w][1] == "sleep"):
                _close(spans, since, w, t, "wait")
        elif ev == "sched_switch":
            prev, nxt = int(f["prev_pid"]), int(f["next_pid"])
            if prev in tree:
                state = "wait" if f.get("prev_state", "S").startswith("R") else "sleep"
                _close(spans, since, prev, t, state)
            if nxt in tree:
                _close(spans, since, nxt, t, "run")
    return tree, spans


def _close(spans, since, tid, t, state):
    if tid in since:
        t0, s0 = since[tid]
        if s0 != "sleep" and t > t0:
            spans[tid].append((t0, t, s0))
    since[tid] = (t, state)


def _occupancy(spans, t0: float, t1: float, width: float) -> tuple[list, list]:
    """Per bin: seconds of running and of runnable (waiting) time of the given spans."""
    n = int((t1 - t0) / width) + 1
    run, wait = [0.0] * n, [0.0] * n
    for a, b, s in spans:
        a, b = max(a, t0), min(b, t1)
        i = int((a - t0) / width)
        while a < b and i < n:
            e = min(b, t0 + (i + 1) * width)
            (run if s == "run" else wait)[i] += e - a
            a, i = e, i + 1
    return run, wait


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        return _child(sys.argv[2], sys.argv[3:])
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--bin", type=float, default=20.0, help="ms per column")
    ap.add_argument("--size", type=int, default=4096)
    args = ap.parse_args()
    svg = Path(args.scene) if args.scene.endswith(".svg") else SCENES / f"{args.scene}.svg"
    env = dict(os.environ, TILERAST_BACKGROUND_COMPILE="0")
    env.pop("PYTHONDONTWRITEBYTECODE", None)   # as installed: bytecode read, not compiled
    with tempfile.TemporaryDirectory() as d:
        stamps_file, data, out = (os.path.join(d, n) for n in ("stamps", "perf.data", "o.png"))
        argv = ["render", str(svg), "-o", out, "--width", str(args.size), "--height",
                str(args.size), "--sample-rate", "4", "--workers", str(args.workers),
                "--timings"]
        cmd = [sys.executable, str(Path(__file__).resolve()), "--child", stamps_file] + argv
        subprocess.run(cmd, env=env, capture_output=True, check=True)   # warm the caches
        load = Path("/proc/loadavg").read_text().split()[0]
        perf = subprocess.Popen(["perf", "sched", "record", "-k", "CLOCK_MONOTONIC", "-o",
                                 data, "--"] + cmd, env=env, stderr=subprocess.PIPE, text=True)
        _, err = perf.communicate(timeout=600)   # a hang guard
        if perf.returncode != 0:
            sys.exit(f"perf sched record failed: {err.strip()[-300:]}")
        noted = json.loads(Path(stamps_file).read_text())
        stamps, root = noted["stamps"], noted["pid"]
        timings = [ln for ln in err.splitlines() if ln.startswith("tilerast:")]
        tree, spans = _states(data, root)
    _report(tree, spans, root, stamps, args, load, timings)


def _report(tree, spans, root, stamps, args, load, timings) -> None:
    tids = [t for t in tree if spans.get(t)]
    t0 = min(a for t in tids for a, _, _ in spans[t])
    t1 = max(b for t in tids for _, b, _ in spans[t])
    width = args.bin / 1000
    print(f"{args.scene}, {args.workers} workers, {args.size}^2 4x4; loadavg {load}; "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    print(*timings, sep="\n")
    print(f"exec to exit {1000 * (t1 - t0):.0f} ms; one column = {args.bin:g} ms")
    rows = []
    for tid in sorted(tids):
        proc = tree[tid]
        role = "parent" if tid == root else (f"parent thread {tid}" if proc == root
                                             else f"process {proc} thread {tid}"
                                             if proc != tid else f"child process {tid}")
        run, wait = _occupancy(spans[tid], t0, t1, width)
        busy = sum(run)
        if busy < 0.002:
            continue
        line = "".join("#" if r > width / 2 else "+" if r > width / 20 else
                       "r" if w > width / 2 else "." for r, w in zip(run, wait))
        rows.append((role, busy, line))
    for role, busy, line in rows:
        print(f"{role:>28} {1000 * busy:6.0f} ms |{line}|")
    marks = sorted((1000 * (t - t0), name) for name, t in stamps)
    print("stamps (ms from exec):", ", ".join(f"{n} {m:.0f}" for m, n in marks))
    # the idle core time: per bin, CORES minus the tree's threads running or runnable
    allspans = [s for t in tids for s in spans[t]]
    run, wait = _occupancy(allspans, t0, t1, width)
    idle = [max(0.0, CORES * width - min(CORES * width, r + w)) for r, w in zip(run, wait)]
    bounds = [(0.0, "start-up")] + [(m, n) for m, n in marks if n.endswith(("start", "end",
                                                                              "returned"))]
    bounds.append((1000 * (t1 - t0), "exit"))
    # the running time of the pool's workers (the tree's other processes) per span
    workers = [s for t in tids if tree[t] != root for s in spans[t]]
    wrun, _ = _occupancy(workers, t0, t1, width)
    print("idle core time per span (ms):")
    for (a, na), (b, nb) in zip(bounds, bounds[1:]):
        i0, i1 = int(a / args.bin), int(b / args.bin)
        part = sum(idle[i0:i1]) * 1000
        if b - a >= 1:
            print(f"  {na} .. {nb}: {b - a:.0f} ms wall, {part:.0f} ms idle core time, "
                  f"workers running {1000 * sum(wrun[i0:i1]):.0f} ms")
    print(f"  total: {1000 * sum(idle):.0f} ms idle core time of "
          f"{CORES * 1000 * (t1 - t0):.0f}; busy {1000 * sum(run):.0f} ms, runnable but "
          f"not running {1000 * sum(wait):.0f} ms")


if __name__ == "__main__":
    main()
