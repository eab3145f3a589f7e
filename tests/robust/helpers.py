"""Shared helpers of the robustness tests: SVG documents in memory and the pipeline
in-process."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from frontend.api import render_file
from frontend.flatten import flatten_scene
from frontend.svg import load_scene
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

CORPUS = Path(__file__).resolve().parent / "corpus"
REPO = Path(__file__).resolve().parents[2]


def doc(body: str, attrs: str = 'width="40" height="40"') -> bytes:
    return ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
            '%s>%s</svg>' % (attrs, body)).encode()


def render(source, **kw) -> tuple[np.ndarray, list[str]]:
    """The whole pipeline in-process: (image, warnings)."""
    settings = RenderSettings(sample_rate=kw.pop("sample_rate", 4), workers=kw.pop("workers", 1),
                              tile_size=kw.pop("tile_size", 64))
    r = render_file(source, settings=settings, **kw)
    return r.image, r.warnings


def commands_and_setup(source, w: int, h: int, n: int, viewport: Viewport | None = None):
    """The CommandList of an SVG at w x h and its setup scene (for per-sample checks)."""
    scene = load_scene(source)
    vp = viewport or Viewport.fit(scene.width, scene.height, w, h)
    cl = flatten_scene(scene, vp.scale)
    sc, stats = setup_commands(cl, vp.get_matrix(), w, h, "linear")
    return cl, vp, sc, stats


def render_view(source, viewport: Viewport, n: int = 4) -> np.ndarray:
    scene = load_scene(source)
    cl = flatten_scene(scene, viewport.scale)
    return render_commands(cl, viewport, RenderSettings(sample_rate=n, workers=1)).image
