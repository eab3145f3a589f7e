"""The tile kernel's variants (tilerast.tile.VARIANTS): a variant leaves out the code of the
features a frame lacks, and must draw every frame it is chosen for exactly as the full kernel
does, pixel for pixel and counter for counter (bar the CPU cycles)."""
import itertools

import numpy as np
import pytest

from frontend.flatten import flatten_scene
from frontend.svg import load_scene
from tilerast import tile
from tilerast.blend import new_tile_state
from tilerast.frame import RenderSettings, prepare
from tilerast.raster_tri import new_stencil
from tilerast.viewport import Viewport

HEAD = '<svg xmlns="http://www.w3.org/2000/svg" width="80" height="60">'
# one scene per variant but the full one, each holding every feature of its variant
SCENES = {
    0: HEAD + '<rect x="3.3" y="2.7" width="50" height="30" fill="#c30" fill-opacity="0.7"/>'
              '<circle cx="40" cy="30" r="22" fill="#06c" fill-rule="evenodd"/>'
              '<path d="M0 0 L80 60 L0 60 L20 40 L5 5 Z" fill="#0a0" fill-opacity="0.5"/></svg>',
    1: HEAD + '<polygon points="2,3 70,10 30,55" fill="#c0c" fill-opacity="0.6"/>'
              '<rect x="10" y="10" width="60" height="40" fill="#fc0" fill-opacity="0.8"/>'
              '<polygon points="60,2 78,40 40,50" fill="#0cc"/></svg>',
    2: HEAD + '<polygon points="2,3 70,10 30,55" fill="#c0c" fill-opacity="0.6"/>'
              '<rect x="10" y="10" width="60" height="40" fill="#fc0" fill-opacity="0.8"/>'
              '<path d="M0 30 L80 31" stroke="#000" stroke-width="0.3"/>'
              '<polygon points="60,2 78,40 40,50" fill="#0cc"/></svg>',
    3: HEAD + '<defs><linearGradient id="g"><stop offset="0" stop-color="red"/>'
              '<stop offset="1" stop-color="blue" stop-opacity="0.4"/></linearGradient></defs>'
              '<circle cx="40" cy="30" r="25" fill="url(#g)"/>'
              '<rect x="0" y="0" width="80" height="60" fill="url(#g)" fill-opacity="0.3"/>'
              '<polygon points="2,3 70,10 30,55" fill="#c0c" fill-opacity="0.6"/></svg>',
    4: HEAD + '<defs><linearGradient id="g"><stop offset="0" stop-color="red"/>'
              '<stop offset="1" stop-color="blue" stop-opacity="0.4"/></linearGradient></defs>'
              '<circle cx="40" cy="30" r="25" fill="url(#g)"/>'
              '<rect x="0" y="0" width="80" height="60" fill="url(#g)" fill-opacity="0.3"/>'
              '<path d="M0 10 L80 50" stroke="url(#g)" stroke-width="0.4"/>'
              '<polygon points="2,3 70,10 30,55" fill="#c0c" fill-opacity="0.6"/></svg>',
}


def _job(svg, n):
    scene = load_scene(svg.encode())
    view = Viewport.fit(scene.width, scene.height, scene.width, scene.height)
    return prepare(flatten_scene(scene, view.scale), view, RenderSettings(sample_rate=n), {})


def _draw(job, variant):
    """The frame and its counters (without the cycles), drawn by the kernel's `variant`."""
    out = np.zeros((job.height, job.width, 4), np.uint8)
    counts = np.zeros((len(job.bins.tri_off) - 1, 5), np.int64)
    tile.raster_tiles_kernel(job.order, job.scene, job.bins, new_stencil(job.tile_size,
                             job.sample_rate), new_tile_state(job.layers, job.tile_size,
                             job.sample_rate), job.sample_rate, job.tile_size, job.width,
                             job.height, job.background, job.lut, out, counts, 0,
                             *(True if f else None for f in variant))
    return out, counts[:, :4]


def test_each_variant_can_be_chosen_and_the_last_is_full():
    """No variant has every feature of a later one (the later would never be the first that
    covers a frame)."""
    assert tile.VARIANTS[-1] == tile.FULL == (True,) * len(tile.FEATURES)
    for i, earlier in enumerate(tile.VARIANTS):
        for later in tile.VARIANTS[i + 1:]:
            assert not all(a or not b for a, b in zip(earlier, later))


@pytest.mark.parametrize("needs", list(itertools.product((False, True), repeat=4)))
def test_every_frame_gets_a_variant_with_all_it_holds(needs, monkeypatch):
    monkeypatch.setattr(tile, "frame_features", lambda sc, bins: needs)
    monkeypatch.setattr(tile, "_called", set())
    monkeypatch.setattr(tile, "FULL_MARK", "no such file")
    v = tile.tile_variant(None, None)
    assert v in tile.VARIANTS and all(f or not need for f, need in zip(v, needs))
    assert v == next(w for w in tile.VARIANTS if all(f or not x for f, x in zip(w, needs)))


@pytest.mark.parametrize("index", sorted(SCENES))
@pytest.mark.parametrize("n", [1, 4])
def test_a_variant_draws_as_the_full_kernel(index, n):
    job = _job(SCENES[index], n)
    needs = tile.frame_features(job.scene, job.bins)
    # the scene holds what its variant has and no less: it is the variant a first render takes
    assert next(v for v in tile.VARIANTS if all(f or not x for f, x in zip(v, needs))) == \
        tile.VARIANTS[index]
    image, counts = _draw(job, tile.VARIANTS[index])
    full_image, full_counts = _draw(job, tile.FULL)
    assert image.any() and counts[:, 0].sum() > 0
    np.testing.assert_array_equal(image, full_image)
    np.testing.assert_array_equal(counts, full_counts)


def test_a_variant_called_once_serves_the_frames_it_covers(monkeypatch):
    """and a frame it does not cover takes the full kernel."""
    monkeypatch.setattr(tile, "_called", {tile.VARIANTS[2]})
    monkeypatch.setattr(tile, "FULL_MARK", "no such file")
    job = _job(SCENES[0], 1)
    assert tile.tile_variant(job.scene, job.bins) == tile.VARIANTS[2]
    assert tile.variant_ready(job.scene, job.bins)
    monkeypatch.setattr(tile, "_called", {tile.VARIANTS[0]})
    # a second kind of frame in one process takes the full kernel, not the next variant
    tris = _job(SCENES[1], 1)
    assert tile.tile_variant(tris.scene, tris.bins) == tile.FULL
    layered = _job(HEAD + '<g opacity="0.5"><rect width="9" height="9"/>'
                          '<rect x="4" width="9" height="9" fill="red"/></g></svg>', 1)
    assert tile.tile_variant(layered.scene, layered.bins) == tile.FULL
    assert not tile.variant_ready(layered.scene, layered.bins)
