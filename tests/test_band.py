"""Bands of a frame (tilerast.band) against the whole frame, and the BigTIFF writer."""
from __future__ import annotations

import base64
import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from frontend.batch import flatten_for
from frontend.cli import main
from frontend.svg import load_scene
from tilerast.band import FrameSetup, band_rows, restrict_rows
from tilerast.render import RenderSettings, render_commands
from tilerast.tiff import TIFF_TILE, compress_band, write_tiff
from tilerast.viewport import Viewport

ROOT = Path(__file__).resolve().parents[1]


def _png_uri() -> str:
    rng = np.random.default_rng(3)
    buf = io.BytesIO()
    Image.fromarray(rng.integers(0, 256, (12, 9, 4), dtype=np.uint8)).save(buf, "PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


# Everything a band could cut wrongly: edges ending exactly on band rows (y = 32, 64 at 64
# px a tile in this 1:1 frame), a hairline and a thick stroke across them, a group with
# opacity (a layer), gradients and an image whose texel lookups depend on the absolute row,
# and evenodd over nonzero.
MIXED = f"""<svg xmlns="http://www.w3.org/2000/svg" width="150" height="200">
  <linearGradient id="g" x1="0" y1="0" x2="0" y2="1"><stop offset="0" stop-color="#f00"/>
    <stop offset="1" stop-color="#00f" stop-opacity="0.5"/></linearGradient>
  <radialGradient id="r" cx="0.3" cy="0.6" r="0.7"><stop offset="0" stop-color="#ff0"/>
    <stop offset="1" stop-color="#0a0"/></radialGradient>
  <rect x="3" y="32" width="40" height="32" fill="url(#g)"/>
  <path d="M10 10 L140 64 L20 190 Z M30 40 L120 70 L40 160 Z" fill="#08c" fill-rule="evenodd"/>
  <circle cx="90" cy="128" r="50" fill="url(#r)" stroke="#222" stroke-width="7"/>
  <g opacity="0.6"><rect x="60" y="50" width="70" height="100" fill="#c0c"/>
    <path d="M0 63.5 C 50 200 100 -50 150 128" stroke="#000" stroke-width="0.4" fill="none"/>
  </g>
  <line x1="5" y1="195" x2="145" y2="1" stroke="#fa0" stroke-width="0.7"/>
  <filter id="b"><feGaussianBlur stdDeviation="3"/></filter>
  <rect x="20" y="100" width="40" height="50" fill="#0c8" filter="url(#b)"/>
  <image x="70" y="100" width="77" height="95" href="{_png_uri()}"
         preserveAspectRatio="none" transform="rotate(12 100 140)"/>
</svg>""".encode()


def _frame(svg, w, h, settings=RenderSettings(tile_size=64, workers=1, sample_rate=3)):
    scene = load_scene(svg)
    vp = Viewport.fit(scene.width, scene.height, w, h)
    return flatten_for(scene, vp, settings), vp


@pytest.mark.parametrize("source,size", [(MIXED, (150, 200)), (MIXED, (301, 389)),
                                         (ROOT / "svg/samples/tilerast-demo.svg", (480, 320))])
@pytest.mark.parametrize("tile,rows", [(64, 64), (16, 48), (32, 1)])
def test_bands_are_the_rows_of_the_whole_frame(source, size, tile, rows):
    settings = RenderSettings(tile_size=tile, workers=1, sample_rate=3)
    cl, vp = _frame(source, *size, settings)
    whole = render_commands(cl, vp, settings).image
    frame = FrameSetup(cl, vp, settings)
    bands = band_rows(vp.height, tile, rows)
    assert len(bands) >= 3 and bands[-1][1] == vp.height
    parts = [frame.render_rows(a, b) for a, b in bands]
    assert [p.shape[0] for p in parts] == [b - a for a, b in bands]
    np.testing.assert_array_equal(np.concatenate(parts), whole)


def test_band_rows_are_whole_tile_rows():
    assert band_rows(200, 64, 100) == [(0, 128), (128, 200)]
    assert band_rows(64, 64, 1) == [(0, 64)]
    cl, vp = _frame(MIXED, 150, 200)
    frame = FrameSetup(cl, vp, RenderSettings(tile_size=64, workers=1))
    for rows in [(32, 64), (0, 100), (64, 64), (128, 201)]:
        with pytest.raises(ValueError, match="band rows"):
            frame.render_rows(*rows)


def test_restrict_rows_keeps_only_what_meets_the_band():
    cl, vp = _frame(MIXED, 150, 200)
    full = FrameSetup(cl, vp, RenderSettings(tile_size=64, workers=1)).scene
    filled = lambda box: box[:, 1] < box[:, 3]
    for rows in [(0, 64), (64, 128), (128, 200)]:
        sc = restrict_rows(full, *rows)
        for box in (sc.tri_bbox, sc.seg_bbox, sc.draw_bbox[filled(sc.draw_bbox)]):
            assert ((box[:, 1] >= rows[0]) & (box[:, 3] <= rows[1]) & filled(box)).all()
    # the image and the blur's pre-pass, drawn as an image (two triangles each), start
    # below row 64
    top = restrict_rows(full, 0, 64)
    assert filled(top.draw_bbox).sum() < filled(full.draw_bbox).sum()
    assert len(full.tri_xy) == 4 and len(top.tri_xy) == 0
    assert len(top.edge_fx) == len(full.edge_fx)   # edges stay; the boxes bound their bins


def test_a_band_larger_than_max_pixels_is_refused():
    cl, vp = _frame(MIXED, 150, 200)
    frame = FrameSetup(cl, vp, RenderSettings(tile_size=64, workers=1, max_pixels=150 * 64))
    assert frame.render_rows(0, 64).shape == (64, 150, 4)
    with pytest.raises(ValueError, match="exceeds"):
        frame.render_rows(0, 128)


def test_tiff_holds_the_bands_exactly(tmp_path):
    import tifffile
    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, (2 * TIFF_TILE + 37, TIFF_TILE + 3, 4), dtype=np.uint8)
    img[:40] = 0   # flat rows compress: the tiles are not stored raw
    bands = [compress_band(img[y:y + TIFF_TILE]) for y in range(0, img.shape[0], TIFF_TILE)]
    assert all(len(b) == 2 for b in bands)
    write_tiff(tmp_path / "a.tif", img.shape[1], img.shape[0], iter(bands))
    with tifffile.TiffFile(tmp_path / "a.tif") as t:
        page = t.pages[0]
        assert t.is_bigtiff and page.is_tiled and page.tilewidth == TIFF_TILE
        assert page.compression == 8   # deflate
        np.testing.assert_array_equal(page.asarray(), img)
    assert [p.name for p in tmp_path.iterdir()] == ["a.tif"]   # no temporary left


def test_a_failed_tiff_leaves_no_file(tmp_path):
    def broken():
        yield compress_band(np.zeros((TIFF_TILE, 10, 4), np.uint8))
        raise OSError("disk full")
    with pytest.raises(OSError, match="disk full"):
        write_tiff(tmp_path / "a.tif", 10, 2 * TIFF_TILE, broken())
    assert list(tmp_path.iterdir()) == []


def test_cli_tif_output_equals_the_png_render(tmp_path):
    import tifffile
    src = tmp_path / "m.svg"
    src.write_bytes(MIXED)
    for workers in ("1", "2"):
        assert main(["render", str(src), "-o", str(tmp_path / f"m{workers}.tif"), "--width",
                     "300", "--workers", workers, "--tile-size", "32"]) == 0
    assert main(["render", str(src), "-o", str(tmp_path / "m.png"), "--width", "300",
                 "--workers", "1"]) == 0
    png = np.asarray(Image.open(tmp_path / "m.png").convert("RGBA"))
    assert png.shape == (400, 300, 4)
    for workers in ("1", "2"):
        np.testing.assert_array_equal(tifffile.imread(tmp_path / f"m{workers}.tif"), png)


def test_cli_tif_output_warns_as_the_png_render_does(tmp_path, capsys):
    src = tmp_path / "w.svg"
    # one warning from the parser, one from the flattener (group opacity folded past 32)
    src.write_text('<svg width="20" height="20">' + '<g opacity="0.9"><rect width="9" '
                   'height="9" transform="matrix(1 0"/>' * 40 + '</g>' * 40 + '</svg>')
    assert main(["render", str(src), "-o", str(tmp_path / "w.png"), "--workers", "1"]) == 0
    png = capsys.readouterr().err
    assert main(["render", str(src), "-o", str(tmp_path / "w.tif"), "--workers", "1"]) == 0
    assert capsys.readouterr().err == png and png.count("warning") == 3
    assert "nested deeper" in png
