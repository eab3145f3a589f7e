"""Accuracy of the image filters under minification: error against the exact area average.

Input: none (a zone-plate texture is generated). Output: a markdown table per placement on
stdout, also written into bench/RESULTS.md under the heading "Image filter error" (the
section is replaced, the rest of the file is kept).

    python bench/image_filter_error.py

Texture: a 512 x 512 grey zone plate, 0.5 + 0.5 cos(pi r^2 / 512), whose frequency rises
from 0 at the centre to the Nyquist limit at the edge: every minification aliases somewhere.
It is drawn by the real renderer (sRGB blend space, so codes average as numbers; 1 sample per
pixel: the interior is shaded once per pixel whatever the sample rate) at 1/k of its size,
k = 2, 4, 8, 16, and compared on the interior (a 1-pixel frame left out) with
- "aligned": the image offset by (0.37, 0.61) px. The exact area average of the texture (a
  piecewise-constant function of texels) over each pixel square is W_y T W_x^T with W the
  1D overlap lengths of pixel and texel intervals: exact, no sampling.
- "rotated": rotated by 30 degrees about the centre. Reference: the mean of (4k)^2 stratified
  point samples of the texture per pixel (16 per texel area).
Error: mean absolute difference in 8-bit codes (0..255).
"""
from __future__ import annotations

import datetime
import platform
import re
from pathlib import Path

import numpy as np

from tilerast.affine import Affine
from tilerast.commands import CommandListBuilder, ImageFilter, Rule
from tilerast.render import RenderSettings, render_commands
from tilerast.viewport import Viewport

SIZE = 512
FACTORS = (2, 4, 8, 16)
OFFSET = (0.37, 0.61)
ROTATION = 30.0
RESULTS = Path(__file__).with_name("RESULTS.md")
HEADING = "## Image filter error"


def zone_plate(n: int = SIZE) -> np.ndarray:
    c = np.arange(n) + 0.5 - n / 2
    r2 = c[None, :] ** 2 + c[:, None] ** 2
    return np.floor(255 * (0.5 + 0.5 * np.cos(np.pi * r2 / n)) + 0.5)


def _overlap(npix: int, ntex: int, k: int, off: float) -> np.ndarray:
    """(npix, ntex) lengths of [k(x - off), k(x + 1 - off)) & [i, i + 1), divided by k."""
    x0 = (np.arange(npix)[:, None] - off) * k
    i = np.arange(ntex)[None, :]
    return np.clip(np.minimum(x0 + k, i + 1) - np.maximum(x0, i), 0, None) / k


def _render(tex: np.ndarray, to_screen: Affine, w: int, h: int, filt: ImageFilter):
    b = CommandListBuilder()
    px = np.repeat(tex.astype(np.uint8)[..., None], 4, axis=2)
    px[..., 3] = 255
    p = b.image_paint(px, to_screen, 1.0, filt)
    n = tex.shape[0]
    b.fill(to_screen.apply(np.array([[0, 0], [n, 0], [n, n], [0, n]], float)),
           [[0, 1, 2], [0, 2, 3]], Rule.NONZERO, p)
    out = render_commands(b.build(), Viewport.fit(w, h, w, h),
                          RenderSettings(sample_rate=1, workers=1, color_space="srgb"))
    return out.image[..., 0].astype(np.float64)


def aligned_case(tex: np.ndarray, k: int):
    n = tex.shape[0] // k
    to_screen = Affine.translate(*OFFSET) @ Affine.scale(1.0 / k)
    ref = _overlap(n, SIZE, k, OFFSET[1]) @ tex @ _overlap(n, SIZE, k, OFFSET[0]).T
    return to_screen, n, ref


def rotated_case(tex: np.ndarray, k: int):
    n = tex.shape[0] // k
    to_screen = (Affine.translate(n / 2, n / 2) @ Affine.rotate(ROTATION)
                 @ Affine.scale(1.0 / k) @ Affine.translate(-SIZE / 2, -SIZE / 2))
    s = 4 * k
    inv = to_screen.inverse()
    ref = np.zeros((n, n))
    sub = (np.arange(s) + 0.5) / s
    for j in range(n):   # row by row: (n * s) x s samples at a time
        xs, ys = np.meshgrid(np.repeat(np.arange(n), s) + np.tile(sub, n), j + sub)
        u, v = inv.apply(np.stack([xs.ravel(), ys.ravel()], axis=1)).T
        inside = (u >= 0) & (u < SIZE) & (v >= 0) & (v < SIZE)
        val = np.where(inside, tex[np.clip(v.astype(int), 0, SIZE - 1),
                                   np.clip(u.astype(int), 0, SIZE - 1)], np.nan)
        ref[j] = val.reshape(s, n, s).mean(axis=(0, 2))
    return to_screen, n, ref


def error_table() -> dict:
    tex = zone_plate()
    table = {}
    for case in (aligned_case, rotated_case):
        for k in FACTORS:
            to_screen, n, ref = case(tex, k)
            keep = np.isfinite(ref)
            keep[[0, -1], :] = keep[:, [0, -1]] = False
            for filt in ImageFilter:
                got = _render(tex, to_screen, n, n, filt)
                table[case.__name__, filt.name.lower(), k] = float(np.abs(got - ref)[keep].mean())
    return table


def markdown(table: dict) -> str:
    lines = [HEADING, "",
             f"{datetime.date.today()}, {platform.node()} ({platform.machine()}); "
             f"`python bench/image_filter_error.py`. Mean absolute error in 8-bit codes against "
             f"the exact area average of a {SIZE}^2 zone plate drawn at 1/k of its size "
             f"(see the script's docstring). Lower is better.", ""]
    for case, title in (("aligned_case", f"aligned, offset {OFFSET} px, exact reference"),
                        ("rotated_case", f"rotated {ROTATION:g} degrees, (4k)^2 samples "
                                         f"per pixel reference")):
        lines += [f"{title}:", "", "| filter | " + " | ".join(f"k = {k}" for k in FACTORS) + " |",
                  "|---|" + "---|" * len(FACTORS)]
        for filt in ImageFilter:
            name = filt.name.lower()
            lines.append(f"| {name} | " + " | ".join(f"{table[case, name, k]:.2f}"
                                                     for k in FACTORS) + " |")
        lines.append("")
    return "\n".join(lines)


def write_results(section: str) -> None:
    text = RESULTS.read_text() if RESULTS.exists() else "# Benchmark results\n"
    pattern = re.compile(re.escape(HEADING) + r"\n.*?(?=\n## |\Z)", re.S)
    if pattern.search(text):
        text = pattern.sub(lambda _: section.rstrip("\n") + "\n", text)
    else:
        text = text.rstrip("\n") + "\n\n" + section
    RESULTS.write_text(text.rstrip("\n") + "\n")


def main() -> None:
    table = error_table()
    worst = [k for k in FACTORS for case in ("aligned_case", "rotated_case")
             if table[case, "trilinear", k] > min(table[case, f, k]
                                                  for f in ("nearest", "bilinear"))]
    section = markdown(table)
    print(section)
    if worst:
        print(f"trilinear is not the lowest at k = {sorted(set(worst))}")
    write_results(section)


if __name__ == "__main__":
    main()
