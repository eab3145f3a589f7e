"""Offscreen rendering of a piece of a scene: the pre-pass that neighbourhood effects
(filters, pattern tiles) start from.

Input: scene nodes (`Group`, `Shape`, `Image` of `frontend.scene`), the affine that maps
their user space to device pixels, an integer device rectangle (x0, y0, width, height) and
the frame's sample rate and colour space. Output: `render_nodes_offscreen` returns an
(height, width, 4) uint8 array, straight-alpha RGBA, whose pixel (0, 0) is device pixel
(x0, y0) of the frame.

The nodes go through the same flatten, bin and raster stages as the frame (in-process, one
worker), so what an effect sees is exactly what the frame would have drawn there: the same
sample lattice, as the device rectangle's origin is a whole pixel. The flatten is the
caller's (`flatten`: frontend.flatten.flatten_scene, handed down by the flattener whose
effect this is), as the flatten calls effects that draw through here again: this module
imports neither the flattener nor frontend.api, so there is no import cycle.
"""
from __future__ import annotations

import numpy as np

from dataclasses import dataclass

from tilerast.affine import Affine
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import max_canvas_check
from tilerast.viewport import Viewport

from .blocks import needs_blocks, render_blocks
from .scene import Group, Scene


@dataclass(frozen=True)
class Frame:
    """What a pre-pass must match in the frame it ends up in."""
    to_device: Affine       # world -> device pixels
    width: int
    height: int
    sample_rate: int = 4
    color_space: str = "linear"

    @staticmethod
    def of(viewport: Viewport, settings: RenderSettings) -> "Frame":
        """The frame a viewport and render settings draw."""
        return Frame(viewport.get_matrix(), viewport.width, viewport.height,
                     settings.sample_rate, settings.color_space)


def render_nodes_offscreen(nodes: list, to_device: Affine,
                           rect: tuple[int, int, int, int], *, sample_rate: int = 4,
                           color_space: str = "linear", warnings: list | None = None,
                           flatten=None) -> np.ndarray:
    """Draw `nodes` (user space mapped to the frame's device space by `to_device`) into the
    device rectangle `rect` = (x0, y0, width, height) on a transparent background; the
    render's warnings are appended to `warnings`. `flatten`: flatten_scene (required for
    any nodes)."""

    x0, y0, w, h = (int(v) for v in rect)
    if w <= 0 or h <= 0:
        return np.zeros((max(h, 0), max(w, 0), 4), np.uint8)
    root = Group(children=list(nodes), transform=Affine.translate(-x0, -y0) @ to_device)
    scene = Scene(float(w), float(h), root, [])
    settings = RenderSettings(sample_rate=sample_rate, workers=1,
                              color_space=color_space).validated()
    # what frontend.api.render_scene does for one worker, step for step
    max_canvas_check(w, h, settings.max_pixels)
    viewport = Viewport.fit(scene.width, scene.height, w, h)
    commands = flatten(scene, viewport.scale, workers=1, frame=Frame.of(viewport, settings))
    result = (render_blocks(commands, viewport, settings) if needs_blocks(w, h)
              else render_commands(commands, viewport, settings))
    if warnings is not None:
        warnings.extend(scene.warnings + result.warnings)
    return result.image

