"""Content outside its clips' and masks' box is culled before it is flattened
(frontend.clip_cull): the culled elements make no draws, and the image is the one drawn
without the cull, byte for byte, for strokes, hairlines and rotated clips near the box."""
from __future__ import annotations

import numpy as np
import pytest

from frontend import clip_cull
from frontend.api import render_svg
from frontend.flatten import flatten_scene
from frontend.svg import load_scene

from .test_clipmask import _svg


def _draws(svg: bytes) -> int:
    return len(flatten_scene(load_scene(svg)).draws)


def test_content_outside_the_clip_box_makes_no_draws():
    clip = '<clipPath id="c"><rect x="10" y="10" width="20" height="20"/></clipPath>'
    inside = '<rect x="12" y="12" width="5" height="5" fill="#f00"/>'
    far = ('<rect x="60" y="60" width="5" height="5" fill="#0f0" stroke="#000"/>'
           '<g transform="translate(40 0)"><circle cx="20" cy="20" r="4" fill="#00f"/></g>')
    both = _draws(_svg(f'{clip}<g clip-path="url(#c)">{inside}{far}</g>'))
    alone = _draws(_svg(f'{clip}<g clip-path="url(#c)">{inside}</g>'))
    assert both == alone
    # a mask's region bounds its group the same way
    mask = ('<mask id="m" maskUnits="userSpaceOnUse" x="0" y="0" width="30" height="30">'
            '<rect width="100" height="100" fill="#fff"/></mask>')
    assert _draws(_svg(f'{mask}<g mask="url(#m)">{inside}{far}</g>')) == \
        _draws(_svg(f'{mask}<g mask="url(#m)">{inside}</g>'))
    # an empty clip shows nothing, and draws nothing
    assert _draws(_svg(f'<clipPath id="e"/><g clip-path="url(#e)">{inside}</g>')) == 0


def _near_the_edge() -> bytes:
    """Shapes all around a rotated clip and a masked group, some just outside its box:
    thick miter strokes, hairlines, a filtered group, a point-sized rect, an image."""
    rng = np.random.default_rng(7)
    parts = ['<clipPath id="c"><rect x="30" y="25" width="40" height="30" '
             'transform="rotate(20 50 40)"/></clipPath>',
             '<filter id="f"><feGaussianBlur stdDeviation="3"/></filter>',
             '<mask id="m" maskUnits="userSpaceOnUse" x="20" y="60" width="30" height="25">'
             '<rect width="100" height="100" fill="#fff"/></mask>',
             '<g clip-path="url(#c)">']
    for i in range(60):
        x, y = rng.uniform(0, 100, 2)
        w = rng.uniform(0.2, 6)
        kind = i % 4
        if kind == 0:
            parts.append(f'<path d="M{x:.2f},{y:.2f} l8,1 l-7,2" fill="none" stroke="#123" '
                         f'stroke-width="{w:.2f}" stroke-miterlimit="10"/>')
        elif kind == 1:
            parts.append(f'<line x1="{x:.2f}" y1="{y:.2f}" x2="{x + 9:.2f}" y2="{y:.2f}" '
                         f'stroke="#a0a" stroke-width="0.3"/>')
        elif kind == 2:
            parts.append(f'<rect x="{x:.2f}" y="{y:.2f}" width="{w:.2f}" height="3" '
                         f'fill="#0a0" fill-opacity="0.7"/>')
        else:
            parts.append(f'<g transform="rotate({i * 7} {x:.2f} {y:.2f})"><rect x="{x:.2f}" '
                         f'y="{y:.2f}" width="6" height="2" fill="#f80"/></g>')
    parts.append('<g filter="url(#f)"><rect x="75" y="45" width="4" height="4"/></g>'
                 '<rect x="71" y="50" width="0" height="0" fill="#000"/></g>')
    parts.append('<g mask="url(#m)">' + "".join(
        f'<circle cx="{x:.2f}" cy="{y:.2f}" r="3" fill="#06c" stroke="#000" stroke-width="2"/>'
        for x, y in rng.uniform(10, 95, (40, 2))) + '</g>')
    return _svg("".join(parts))


@pytest.mark.parametrize("tile", [8, 64])
def test_culling_leaves_the_image_as_it_was(monkeypatch, tile):
    svg = _near_the_edge()
    culled = render_svg(svg, tile_size=tile, color_space="srgb")
    kept = len(flatten_scene(load_scene(svg)).draws)
    monkeypatch.setattr(clip_cull, "cull", lambda children, ctm, box: list(children))
    full = render_svg(svg, tile_size=tile, color_space="srgb")
    assert len(flatten_scene(load_scene(svg)).draws) > kept   # something was culled
    assert np.array_equal(culled, full)
    assert culled[..., 3].any()


@pytest.mark.parametrize("case", ["mask", "clip"])
def test_a_nested_mask_or_clip_in_its_own_units_bounds_by_the_content_box(monkeypatch, case):
    """A userSpaceOnUse mask (clipPath) whose own mask (clip-path) is in objectBoundingBox
    units (resvg's masking/mask/mask-on-self): the inner one's box is the content's, not
    empty, so nothing is culled that shows, and the image is the one drawn without the cull."""
    content = '<rect x="20" y="20" width="60" height="60" fill="#0a0"/>'
    if case == "mask":
        defs = ('<mask id="inner"><rect x="30" y="30" width="40" height="40" fill="#888"/>'
                '</mask><mask id="outer" mask="url(#inner)" maskUnits="userSpaceOnUse">'
                '<rect x="20" y="20" width="60" height="60" fill="#fff"/></mask>')
        svg = _svg(f'{defs}<g mask="url(#outer)">{content}</g>')
    else:
        defs = ('<clipPath id="inner" clipPathUnits="objectBoundingBox">'
                '<rect x="0.25" y="0.25" width="0.5" height="0.5"/></clipPath>'
                '<clipPath id="outer" clip-path="url(#inner)">'
                '<rect x="10" y="10" width="80" height="80"/></clipPath>')
        svg = _svg(f'{defs}<g clip-path="url(#outer)">{content}</g>')
    culled = render_svg(svg, color_space="srgb")
    assert culled[50, 50, 3] > 0   # the middle shows: the gray mask, the inner clip's square
    monkeypatch.setattr(clip_cull, "cull", lambda children, ctm, box: list(children))
    assert np.array_equal(culled, render_svg(svg, color_space="srgb"))
