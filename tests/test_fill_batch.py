"""Plain fills drawn in bulk (frontend.fill_batch) give the CommandList of one shape at a time.

Every SVG shipped in the repository (svg/, the robustness corpus) and the seed SVGs of
../shared are flattened twice, at two view scales: with the batch (its minimum size set to 1,
so that every run of plain fills takes it) and with no shape taken as a plain fill. Every
array of the two CommandLists must be the same, byte for byte.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import frontend.fill_batch as fill_batch
import frontend.flatten as flatten
from frontend.svg import SvgError, load_scene

from .shared_data import BENCH_SCENES, seed_files

REPO = Path(__file__).resolve().parents[1]
OWN = sorted((REPO / "svg").rglob("*.svg")) + sorted((REPO / "tests").rglob("*.svg"))
FIELDS = ("points", "triangles", "segments", "edges", "draws", "paints")


def _both(scene, scale, monkeypatch):
    monkeypatch.setattr(fill_batch, "MIN_BATCH", 1)
    batched = flatten.flatten_scene(scene, scale)
    with monkeypatch.context() as m:
        m.setattr(flatten, "is_plain_fill", lambda s: False)
        single = flatten.flatten_scene(scene, scale)
    return batched, single


def _same(files, monkeypatch):
    checked = 0
    for f in files:
        try:
            scene = load_scene(f)
        except SvgError:
            continue   # the corpus holds files that are meant to fail
        for scale in (1.0, 3.7):
            a, b = _both(scene, scale, monkeypatch)
            for name in FIELDS:
                x, y = getattr(a, name), getattr(b, name)
                assert x.dtype == y.dtype and x.shape == y.shape, (f, scale, name)
                assert x.tobytes() == y.tobytes(), (f, scale, name)
            checked += 1
    return checked


def test_batched_fills_equal_one_by_one_on_the_repository_svgs(monkeypatch):
    assert _same(OWN, monkeypatch) > 50


def test_batched_fills_equal_one_by_one_on_the_seed_and_bench_svgs(monkeypatch):
    files = seed_files() + (sorted(BENCH_SCENES.glob("*.svg")) if BENCH_SCENES.exists() else [])
    if not files:
        pytest.skip("../shared is absent (the seed and bench SVGs live beside the project)")
    assert _same(files, monkeypatch) >= len(files)


def test_a_batch_takes_the_plain_fills_only():
    """The batch's test, shape by shape: coloured fills only, no stroke, no dot."""
    from frontend.scene import Color, Fill, LinearGradient, PathData, Shape, Stroke
    tri = PathData(np.array([0, 1, 1, 4], np.uint8),
                   np.array([[0, 0], [4, 0], [0, 4]], np.float64))
    red = Color(1, 0, 0)
    assert fill_batch.is_plain_fill(Shape(tri, fill=Fill(red)))
    assert fill_batch.is_plain_fill(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=0.0)))
    assert not fill_batch.is_plain_fill(Shape(tri, fill=Fill(red), stroke=Stroke(red)))
    assert not fill_batch.is_plain_fill(Shape(tri, stroke=Stroke(red)))
    assert not fill_batch.is_plain_fill(Shape(tri, fill=Fill(red), point=True))
    assert not fill_batch.is_plain_fill(Shape(PathData.empty(), fill=Fill(red)))
    grad = LinearGradient(0.0, 0.0, 1.0, 0.0, stops=((0.0, red), (1.0, red)))
    assert not fill_batch.is_plain_fill(Shape(tri, fill=Fill(grad)))
