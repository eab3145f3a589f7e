"""A canvas side past tilerast.limits.MAX_CANVAS_SIDE is refused in one line, not drawn
wrong: fixed point covers the guard box (+-GUARD_PX) only, so a 600,000 px wide canvas
would otherwise come out blank right of x = 131,072 (a shape at x = 500,000 vanished)."""
from __future__ import annotations

import pytest

from frontend.api import render_svg
from frontend.cli import main
from tilerast.limits import GUARD_PX, MAX_CANVAS_SIDE


def _wide(width: int, x: int) -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="4">'
            f'<rect x="{x}" y="0" width="50" height="4" fill="#f00"/></svg>').encode()


def test_a_shape_far_right_on_a_huge_canvas_is_refused_not_lost(tmp_path, capsys):
    assert MAX_CANVAS_SIDE < GUARD_PX
    with pytest.raises(ValueError, match=f"at most {MAX_CANVAS_SIDE} pixels"):
        render_svg(_wide(600_000, 500_000))
    src = tmp_path / "wide.svg"
    src.write_bytes(_wide(600_000, 500_000))
    assert main(["render", str(src), "-o", str(tmp_path / "wide.png"), "--workers", "1"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "at most" in err and not (tmp_path / "wide.png").exists()


def test_the_widest_canvas_allowed_draws_to_its_right_edge():
    img = render_svg(_wide(MAX_CANVAS_SIDE, MAX_CANVAS_SIDE - 50))
    assert img.shape[1] == MAX_CANVAS_SIDE
    assert (img[:, -50:, 0] == 255).all() and (img[:, -50:, 3] == 255).all()
    assert (img[:, :-50, 3] == 0).all()
