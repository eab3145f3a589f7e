"""frontend.offscreen: a piece of a scene drawn into a device rectangle equals the same
pixels of the whole frame (same sample lattice, whole-pixel origin)."""
from __future__ import annotations

import numpy as np

from frontend.api import render_svg
from frontend.flatten import flatten_scene
from frontend.offscreen import render_nodes_offscreen
from frontend.svg import load_scene
from tilerast.affine import Affine

SVG = b"""<svg xmlns="http://www.w3.org/2000/svg" width="40" height="30">
<rect x="3.3" y="2.7" width="20.5" height="11.2" fill="#3a7" transform="rotate(12 10 10)"/>
<circle cx="25" cy="18" r="9.4" fill="#c31" fill-opacity="0.6"/></svg>"""


def test_offscreen_rect_equals_the_frame_there():
    frame = render_svg(SVG, sample_rate=4, color_space="srgb")
    scene = load_scene(SVG)
    part = render_nodes_offscreen(scene.root.children, scene.root.transform, (7, 5, 25, 20),
                                  sample_rate=4, color_space="srgb", flatten=flatten_scene)
    assert part.shape == (20, 25, 4)
    assert part[..., 3].any()
    np.testing.assert_array_equal(part, frame[5:25, 7:32])


def test_offscreen_empty_rect():
    assert render_nodes_offscreen([], Affine(), (0, 0, 0, 5)).shape == (5, 0, 4)
