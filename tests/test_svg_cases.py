"""The scenes in svg/<category>/<feature>/<case>.svg against their reference PNGs.

The test list is the folder tree: drop in an .svg and its .png (made by svg/make_references.py
with resvg, another renderer) and it is tested. Rendered at the PNG's size, 4x4 samples, sRGB
blending, and judged by the conformance metric. A failure writes reference | difference |
output to test-output/svg-cases/<case>.png.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from frontend.api import render_svg

from . import conformance

SVG = Path(__file__).resolve().parents[1] / "svg"
CASES = sorted(p for p in SVG.rglob("*.svg") if p.with_suffix(".png").exists())
OUT = Path(__file__).resolve().parents[1] / "test-output" / "svg-cases"


def save_triptych(path: Path, ref: np.ndarray, out: np.ndarray) -> None:
    h, w = ref.shape[:2]
    d = np.abs(conformance.premultiplied(ref) - conformance.premultiplied(out)).max(axis=-1)
    diff = np.zeros((h, w, 4), np.uint8)
    diff[..., 0] = np.clip(d * 4, 0, 255).astype(np.uint8)
    diff[..., 3] = 255
    white = Image.new("RGBA", (w, h), (255, 255, 255, 255))
    canvas = Image.new("RGBA", (3 * w, h))
    canvas.paste(Image.alpha_composite(white, Image.fromarray(ref)), (0, 0))
    canvas.paste(Image.fromarray(diff), (w, 0))
    canvas.paste(Image.alpha_composite(white, Image.fromarray(out)), (2 * w, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    canvas.save(path)


def test_the_tree_has_cases():
    assert len(CASES) >= 20


@pytest.mark.parametrize("svg", CASES, ids=lambda p: p.relative_to(SVG).as_posix())
def test_scene_matches_reference(svg):
    ref = np.asarray(Image.open(svg.with_suffix(".png")).convert("RGBA"))
    h, w = ref.shape[:2]
    out = render_svg(svg, w, h, sample_rate=4, color_space="srgb")
    mad, bad = conformance.compare(ref, out)
    if not (bad <= conformance.MAX_BAD_PCT and mad <= conformance.MAX_MAD):
        save_triptych(OUT / svg.relative_to(SVG).with_suffix(".png"), ref, out)
        pytest.fail(f"mad={mad:.3f} bad={bad:.3f}% (see {OUT})")
