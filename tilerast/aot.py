"""Kernels compiled ahead of time: the extension module that lets a render start without numba.

Input: `tilerast compile` (or `python -m tilerast.aot`). Output: in the kernel cache folder
(tilerast.jit.CACHE_DIR), the module `tilerast_kernels_<sources hash>` and its manifest (per
kernel, the argument types it was compiled for and the entry's name), which tilerast.jit
loads. Both are written under temporary names and renamed into place, the manifest last, so
a render running meanwhile sees the old state or the new, never half of one. Exit status 0,
or 1 with one line on stderr (no C compiler, no numba.pycc): renders then keep using numba.

How: this process runs the pipeline with TILERAST_AOT=record, where every kernel is a
tilerast.jit.Kernel that notes the argument types of each call made to it from Python. It
renders a corpus of small scenes written to take every path the pipeline has (batched and
lone fills and strokes, hairlines, layers, clips, gradients, images under each filter, every
sample rate, both colour spaces, one and two workers); numba.pycc then compiles each noted
(kernel, argument types) with tilerast.jit.OPTIONS (numpy's error model, the GIL released)
for this CPU. A call with types the corpus never made goes to numba, as before.
"""
from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import zlib

import numpy as np

from . import jit


def _png(pixels: np.ndarray) -> str:
    """An RGBA8 image as a PNG data URI, written by hand (Pillow is not needed here)."""
    h, w, _ = pixels.shape
    raw = b"".join(b"\0" + pixels[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return len(data).to_bytes(4, "big") + body + zlib.crc32(body).to_bytes(4, "big")

    header = w.to_bytes(4, "big") + h.to_bytes(4, "big") + bytes([8, 6, 0, 0, 0])
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) \
        + chunk(b"IEND", b"")
    return "data:image/png;base64," + base64.b64encode(png).decode()


def corpus() -> list[str]:
    rng = np.random.default_rng(7)
    tris = "".join(
        f'<polygon points="{" ".join(f"{x:.2f},{y:.2f}" for x, y in rng.uniform(0, 96, (3, 2)))}"'
        f' fill="#{rng.integers(0, 1 << 24):06x}" fill-opacity="{rng.uniform(0.3, 1):.2f}"/>'
        for _ in range(40))
    strokes = "".join(
        f'<path d="M{rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f} '
        f'Q{rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f} '
        f'{rng.uniform(0, 96):.1f} L{rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f}'
        f'{" z" if i % 3 == 0 else ""}" stroke="#{rng.integers(0, 1 << 24):06x}" '
        f'stroke-width="{1 + i % 4}" fill="{"#fa0" if i % 2 else "none"}" '
        f'stroke-linejoin="{("miter", "round", "bevel")[i % 3]}" '
        f'stroke-linecap="{("butt", "round", "square")[i % 3]}"/>' for i in range(40))
    grid = (np.indices((8, 8)).sum(axis=0) % 2 * 255).astype(np.uint8)
    small = np.dstack([grid, 255 - grid, grid, np.full_like(grid, 200)])
    big = np.repeat(np.repeat(small, 16, axis=0), 16, axis=1)
    head = '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"' \
           ' width="96" height="96" viewBox="0 0 96 96">'
    gradients = (
        '<defs><linearGradient id="l" x1="0" y1="0" x2="1" y2="1" spreadMethod="reflect">'
        '<stop offset="0" stop-color="red"/><stop offset="1" stop-color="blue" '
        'stop-opacity="0.5"/></linearGradient>'
        '<radialGradient id="r" cx="0.5" cy="0.5" r="0.3" fx="0.4" fy="0.4" '
        'spreadMethod="repeat" gradientTransform="rotate(20)"><stop offset="0" '
        'stop-color="#fff"/><stop offset="1" stop-color="#080"/></radialGradient>'
        '<clipPath id="c"><circle cx="48" cy="48" r="30"/></clipPath></defs>')
    # more PATH edges than tilerast.commands.PATH_CHUNK: with two workers they go to the
    # setup thread in parts, whose tile lists are merged
    walk = 48 + np.cumsum(rng.normal(0, 1.5, (3, 70_000, 2)), axis=1) % 60
    many_edges = "".join(f'<polygon points="{" ".join(f"{x:.1f},{y:.1f}" for x, y in part)}"'
                         ' fill="#4a4" fill-opacity="0.5"/>' for part in walk)
    return [
        head + '<rect width="96" height="96" fill="#36c"/></svg>',
        head + many_edges + '</svg>',
        head + '<rect width="96" height="96" fill="white"/>' + tris + '</svg>',
        head + strokes + '</svg>',
        head + gradients +
        '<rect x="4" y="4" width="88" height="40" fill="url(#l)" stroke="url(#r)" '
        'stroke-width="3"/><circle cx="48" cy="66" r="26" fill="url(#r)" fill-opacity="0.8"/>'
        '<ellipse cx="30" cy="30" rx="20" ry="9" fill="none" stroke="#000" '
        'stroke-width="0.4"/><line x1="0" y1="95" x2="95" y2="3" stroke="#c0c" '
        'stroke-width="0.7" shape-rendering="crispEdges"/>'
        '<path d="M10 80 A 20 12 30 1 1 60 80 C 70 90 80 60 90 90 Z" fill="#0a8" '
        'fill-rule="evenodd" stroke="#222" stroke-width="1.5" stroke-dasharray="4 2"/>'
        '<polygon points="5,5 40,5 20,40" fill="#f00"/>'
        '<polygon points="50,50 90,50 50,90 90,90" fill="#00f" shape-rendering="crispEdges"/>'
        '<path d="M70 20 L70 20" stroke="#000" stroke-width="6" stroke-linecap="round"/>'
        '</svg>',
        head + gradients +
        '<g opacity="0.6"><rect x="10" y="10" width="50" height="50" fill="#f80"/>'
        '<g opacity="0.5" transform="rotate(15 48 48) skewX(10)"><circle cx="50" cy="50" r="25"'
        ' fill="#08f"/><rect x="40" y="40" width="30" height="30" fill="#0f8" stroke="#000"'
        ' stroke-width="2"/></g></g>'
        '<g clip-path="url(#c)"><rect x="0" y="0" width="96" height="96" fill="url(#l)"/>'
        '<path d="M0 0 L96 96 M96 0 L0 96" stroke="#fff" stroke-width="5"/>'
        '<path d="M0 48 L96 48" stroke="#000" stroke-width="0.3"/>'
        f'<image x="0" y="0" width="96" height="96" xlink:href="{_png(small)}"/></g>'
        '<svg x="60" y="60" width="30" height="30" viewBox="0 0 10 10">'
        '<circle cx="5" cy="5" r="7" fill="#f0f" stroke="#000" stroke-width="1"/>'
        '<path d="M0 5 L10 5" stroke="#000" stroke-width="0.1"/></svg>'
        f'<image x="2" y="60" width="30" height="30" xlink:href="{_png(big)}"/>'
        f'<image x="34" y="60" width="60" height="30" xlink:href="{_png(small)}" '
        'style="image-rendering:pixelated"/>'
        '</svg>',
    ]


def _harvest() -> None:
    """Render the corpus every way the pipeline can take it (kernels note their calls)."""
    from frontend.api import render_svg
    from frontend.flatten import flatten_scene
    from frontend.svg import load_scene
    from tilerast.clock import seconds_per_cycle
    from tilerast.commands import ImageFilter
    from tilerast.inspect import inspect_pixel
    from tilerast.render import RenderSettings
    from tilerast.viewport import Viewport
    seconds_per_cycle()   # the per-tile times of --debug-tiles
    for svg in corpus():
        data = svg.encode()
        scene = load_scene(data)
        view = Viewport.fit(scene.width, scene.height, 96, 96)
        for n in (1, 4):   # the viewer's pixel inspector
            inspect_pixel(flatten_scene(scene, view.scale), view, RenderSettings(sample_rate=n),
                          40, 50)
        for n in (1, 2, 3, 4, 8):
            for space in ("linear", "srgb"):
                render_svg(data, 96, 96, sample_rate=n, color_space=space, workers=1)
        for workers in (1, 2):
            for f in ImageFilter:
                render_svg(data, 200, 130, sample_rate=4, workers=workers, image_filter=f)
                render_svg(data, 40, 40, sample_rate=4, workers=workers, image_filter=f)


def _exportable(t, boxed: bool) -> bool:
    """Types a compiled entry takes from Python (boxed=False) or hands back (True) by the
    C API alone: arrays, numbers, tuples (named ones only as arguments), None."""
    from numba.core import types
    if isinstance(t, (types.Array, types.Number, types.Boolean, types.NoneType)):
        return True
    if isinstance(t, types.BaseNamedTuple):
        return not boxed and all(_exportable(e, boxed) for e in t.types)
    if isinstance(t, types.BaseTuple):
        return all(_exportable(e, boxed) for e in t.types)
    return False


def _entries() -> tuple[list, dict, list]:
    """(kernel, signature, entry name) to compile, the manifest's kernels, and what was left
    out (as text)."""
    todo, manifest, left = [], {}, []
    by_id = sorted(jit.RECORDED.items(), key=lambda kv: jit.kernel_id(kv[0].py_func))
    for kernel, calls in by_id:
        d, kid = kernel.dispatcher, jit.kernel_id(kernel.py_func)
        for key, argtypes in sorted(calls.items()):
            cres = d.overloads.get(argtypes)
            sig = None if cres is None else cres.signature
            if sig is None or not (all(_exportable(t, False) for t in sig.args)
                                   and _exportable(sig.return_type, True)):
                left.append(f"{kid}({sig.args if sig else key})")
                continue
            name = f"k{len(todo)}"
            todo.append((kernel, sig, name))
            manifest.setdefault(kid, {})[key] = name
    return todo, manifest, left


def _compile(todo: list, out_dir: str) -> str:
    """Compile the entries into the module in out_dir; its file name."""
    import llvmlite.binding as ll
    from numba.pycc import CC, compiler

    class Flags(compiler.Flags):   # pycc compiles with default flags: give it the JIT's
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.error_model = jit.OPTIONS["error_model"]
            self.release_gil = jit.OPTIONS["nogil"]
            self.fastmath = jit.OPTIONS["fastmath"]

    compiler.Flags = Flags
    cc = CC(jit.AOT_MODULE)
    cc.output_dir = out_dir
    cc.target_cpu = ll.get_host_cpu_name()
    cc.verbose = False
    for kernel, sig, name in todo:
        cc.export(name, sig)(kernel.py_func)
    cc.compile()
    return next(f for f in os.listdir(out_dir) if f.startswith(jit.AOT_MODULE))


def build(force: bool = False) -> int:
    if jit.RECORDED is None:   # the kernels must be recording from the first import
        if jit.aot_built() and not force:
            print(f"the kernels are compiled already, in {jit.CACHE_DIR}")
            return 0
        env = dict(os.environ, **{jit.AOT_ENV: "record"})
        return subprocess.run([sys.executable, "-m", "tilerast.aot"], env=env).returncode
    print(f"compiling the kernels ahead of time into {jit.CACHE_DIR} (a few minutes)",
          flush=True)
    t0 = time.perf_counter()
    try:
        _harvest()
    except Exception as e:   # a bug: one line, as the command line reports one
        print(f"tilerast: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    todo, manifest, left = _entries()
    t1 = time.perf_counter()
    tmp = tempfile.mkdtemp(prefix="aot-", dir=jit.CACHE_DIR)
    try:
        try:
            so = _compile(todo, tmp)
        except Exception as e:   # no C compiler, no numba.pycc in this numba, ...
            first = (str(e).strip().splitlines() or [""])[0]
            print(f"tilerast: error: could not compile the kernels ahead of time: "
                  f"{type(e).__name__}: {first}", file=sys.stderr)
            return 1
        os.replace(os.path.join(tmp, so), os.path.join(jit.CACHE_DIR, so))
        with open(os.path.join(tmp, "manifest"), "w") as f:
            json.dump({"file": so, "build": jit.build_tag(), "kernels": manifest}, f, indent=0,
                      sort_keys=True)
        os.replace(os.path.join(tmp, "manifest"), jit.AOT_MANIFEST)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"compiled {len(todo)} entries of {len(manifest)} kernels in "
          f"{time.perf_counter() - t0:.0f} s (the corpus took {t1 - t0:.0f} s)"
          + (f"; left to numba: {', '.join(left)}" if left else ""))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(build())
    except KeyboardInterrupt:   # the command line that started this one says so
        sys.exit(130)
