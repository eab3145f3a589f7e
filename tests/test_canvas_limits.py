"""A canvas larger than one frame (a side past tilerast.limits.MAX_CANVAS_SIDE) renders right,
in blocks (frontend.blocks): fixed point covers a guard box of +-GUARD_PX only, and main
drew nothing right of x = 131,072 on a 600,000 px wide canvas, without a word.

- a shape at x = 500,000 is drawn where it is, and nothing else is;
- a drawing across a block edge is the same drawing moved into one frame, byte for byte (its
  coordinates are dyadic, so moving them by whole pixels is exact in float64 too);
- the output is the same for every tile size and worker count;
- one frame of a larger side is refused in one line (the backend on its own).
"""
from __future__ import annotations

import numpy as np
import pytest

from frontend.api import render_svg
from frontend.blocks import BLOCK
from frontend.cli import main
from tilerast.commands import CommandListBuilder
from tilerast.limits import GUARD_PX, MAX_CANVAS_SIDE
from tilerast.render import RenderSettings, render_commands
from tilerast.viewport import Viewport


def _wide(width: int, body: str, height: int = 4) -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}">'
            f'{body}</svg>').encode()


def test_a_shape_at_x_500000_is_drawn_where_it_is(tmp_path):
    assert 500_000 > 2 * GUARD_PX and BLOCK == MAX_CANVAS_SIDE
    svg = _wide(600_000, '<rect x="500000" y="0" width="50" height="4" fill="#f00"/>')
    img = render_svg(svg, workers=1)
    assert img.shape == (4, 600_000, 4)
    assert (img[:, 500_000:500_050] == (255, 0, 0, 255)).all()
    assert not img[:, :500_000, 3].any() and not img[:, 500_050:, 3].any()
    src = tmp_path / "wide.svg"
    src.write_bytes(svg)
    for tile in ("64", "24"):   # the per-tile overlay too, on tiles that split blocks or not
        assert main(["render", str(src), "-o", str(tmp_path / "wide.png"), "--workers", "1",
                     "--debug-tiles", "--tile-size", tile]) == 0


# a circle, a stroked curve and a translucent triangle across the edge between blocks 3 and 4
ACROSS = ('<circle cx="{x}" cy="20" r="17.25" fill="#08f" fill-opacity="0.7"/>'
          '<path d="M{a} 5 C{x} 60 {x} -20 {b} 30" stroke="#c40" stroke-width="2.5" '
          'fill="none"/><polygon points="{a},38 {b},2 {x},39" fill="#0a0" opacity="0.5"/>')


def test_a_drawing_across_a_block_edge_is_the_drawing_in_one_frame():
    edge = 4 * BLOCK
    across = ACROSS.format(x=edge + 0.25, a=edge - 40.5, b=edge + 41.25)
    far = render_svg(_wide(edge + 300, across, 40), workers=1)
    near = render_svg(_wide(600, ACROSS.format(x=300.25, a=259.5, b=341.25), 40), workers=1)
    assert far[:, edge - 300:].shape == near.shape
    assert np.array_equal(far[:, edge - 300:], near)
    assert far[:, edge - 45:edge + 45, 3].any()


@pytest.mark.slow
def test_blocks_are_the_same_for_every_tile_size_and_worker_count():
    edge = 2 * BLOCK
    svg = _wide(edge + 200, ACROSS.format(x=edge + 0.25, a=edge - 40.5, b=edge + 41.25), 40)
    one = render_svg(svg, workers=1)
    assert np.array_equal(one, render_svg(svg, workers=2))
    assert np.array_equal(one, render_svg(svg, workers=2, tile_size=24))


def test_one_frame_past_the_guard_box_is_refused_in_one_line():
    b = CommandListBuilder()
    b.fill([[0, 0], [8, 0], [0, 8]], [[0, 1, 2]], 0, b.solid_paint((0, 0, 0, 1)))
    with pytest.raises(ValueError, match=f"at most {MAX_CANVAS_SIDE} pixels"):
        render_commands(b.build(), Viewport.fit(8, 8, MAX_CANVAS_SIDE + 1, 4),
                        RenderSettings(workers=1))


def test_the_pixel_limit_still_holds_for_a_huge_canvas(tmp_path, capsys):
    src = tmp_path / "huge.svg"
    src.write_bytes(_wide(600_000, "", 1000))
    assert main(["render", str(src), "-o", str(tmp_path / "huge.png"), "--workers", "1"]) == 1
    assert "exceeds the limit" in capsys.readouterr().err
