"""Flattening in parts on forked processes (frontend.flatten_parallel) gives the serial
flatten's CommandList: the same points, triangles, segments, edges and draws in the same
order, each draw with the same paint, and the same warnings; a failing child's part, or
one no process could be forked for, is flattened by the parent; scenes with images, too
few elements to repay a fork, or no even split are not split."""
from __future__ import annotations

import os

import numpy as np
import pytest

import frontend.flatten_parallel as fp
from frontend.flatten import flatten_scene
from frontend.svg import load_scene


def _scene_svg(n: int = 1500) -> bytes:
    rng = np.random.default_rng(5)
    items = []
    for i in range(n):
        x, y = rng.random(2) * 900
        kind = i % 5
        if kind == 0:
            pts = " ".join(f"{x + dx:.2f},{y + dy:.2f}" for dx, dy in rng.random((5, 2)) * 60)
            items.append(f'<polygon points="{pts}" fill="#{i % 4096:03x}" fill-opacity="0.7"/>')
        elif kind == 1:
            items.append(f'<path d="M{x:.1f} {y:.1f} c 30 -40 60 40 90 0 s 20 30 -10 40" '
                         f'fill="none" stroke="#a{i % 100:02d}" stroke-width="{0.4 + i % 7}" '
                         f'stroke-linejoin="round"/>')
        elif kind == 2:   # a layer: group opacity over two paints
            items.append(f'<g opacity="0.5"><circle cx="{x:.1f}" cy="{y:.1f}" r="20" fill="red"/>'
                         f'<rect x="{x:.1f}" y="{y:.1f}" width="30" height="12" fill="blue"/></g>')
        elif kind == 3 and i == 1203:   # deeper than MAX_LAYER_DEPTH: a warning
            items.append('<g opacity="0.9"><rect width="5" height="5"/>' * 40
                         + '<rect width="4" height="4"/>' + "</g>" * 40)
        elif kind == 3:
            items.append(f'<ellipse cx="{x:.1f}" cy="{y:.1f}" rx="25" ry="9" fill="url(#g)"/>')
        else:
            items.append(f'<line x1="{x:.1f}" y1="{y:.1f}" x2="{x + 50:.1f}" y2="{y + 9:.1f}" '
                         'stroke="green" stroke-width="0.3"/>')
    return ('<svg xmlns="http://www.w3.org/2000/svg" width="1000" height="1000">'
            '<defs><linearGradient id="g"><stop offset="0" stop-color="#fc0"/>'
            '<stop offset="1" stop-color="#09f"/></linearGradient></defs>'
            '<g transform="translate(5 5) scale(0.99)">' + "".join(items) + "</g></svg>").encode()


def _paint_rows(cl):
    """Each draw's paint record (kind, filter, colour, transform, ...), image ids aside."""
    p = cl.paints[np.maximum(cl.draws["paint"], 0)]
    return {k: p[k] for k in ("kind", "filter", "color", "image_to_world", "spread", "radial")}


def _same(a, b):
    for f in ("points", "triangles", "segments", "edges"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    for f in ("op", "rule", "flags", "first", "count", "alpha"):
        assert np.array_equal(a.draws[f], b.draws[f]), f
    assert np.array_equal(a.draws["paint"] >= 0, b.draws["paint"] >= 0)
    pa, pb = _paint_rows(a), _paint_rows(b)
    assert all(np.array_equal(pa[k], pb[k]) for k in pa)


@pytest.mark.parametrize("workers", [2, 3])
def test_parts_give_the_serial_command_list(workers, monkeypatch, forked_pids):
    forks = forked_pids
    monkeypatch.setattr(fp, "MIN_PARALLEL_ELEMENTS", 100)   # a quick scene, split all the same
    svg = _scene_svg()
    serial_scene, parallel_scene = load_scene(svg), load_scene(svg)
    serial = flatten_scene(serial_scene, 2.0)
    parallel = flatten_scene(parallel_scene, 2.0, workers=workers)
    assert len(forks) == workers - 1
    _same(serial, parallel)
    assert parallel_scene.warnings == serial_scene.warnings != []


def test_a_failing_child_is_flattened_again_by_the_parent(monkeypatch):
    parent = os.getpid()
    real = fp.pickle.dumps

    def dumps_in_parent_only(*a, **k):
        if os.getpid() != parent:
            raise RuntimeError("the child fails")
        return real(*a, **k)

    monkeypatch.setattr(fp.pickle, "dumps", dumps_in_parent_only)
    monkeypatch.setattr(fp, "MIN_PARALLEL_ELEMENTS", 100)
    svg = _scene_svg()
    _same(flatten_scene(load_scene(svg), 2.0), flatten_scene(load_scene(svg), 2.0, workers=2))


def test_no_process_to_spare_means_the_parent_flattens_the_rest(monkeypatch):
    def fork():
        raise OSError(11, "Resource temporarily unavailable")

    monkeypatch.setattr(fp.os, "fork", fork)
    monkeypatch.setattr(fp, "MIN_PARALLEL_ELEMENTS", 100)
    svg = _scene_svg()
    _same(flatten_scene(load_scene(svg), 2.0), flatten_scene(load_scene(svg), 2.0, workers=3))


def test_small_lopsided_and_image_scenes_stay_serial(monkeypatch):
    monkeypatch.setattr(fp.os, "fork", lambda: pytest.fail("forked"))
    flatten_scene(load_scene(_scene_svg()), 2.0, workers=2)     # too few elements to repay it
    monkeypatch.setattr(fp, "MIN_PARALLEL_ELEMENTS", 100)
    lopsided = _scene_svg().replace(b'scale(0.99)">', b'scale(0.99)"><circle r="3"/><g>')
    flatten_scene(load_scene(lopsided.replace(b"</g></svg>", b"</g></g></svg>")), 2.0,
                  workers=2)   # a dot, then a group with everything else
    png = ("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJ"
           "RU5ErkJggg==")
    with_image = _scene_svg().replace(b"</g></svg>", f'<image width="9" height="9" href="data:'
                                      f'image/png;base64,{png}"/></g></svg>'.encode())
    flatten_scene(load_scene(with_image), 2.0, workers=2)


def test_work_weighs_plain_fills_less():
    """A plain fill is drawn in bulk with the plain fills before and after it, in whatever
    groups, and weighs PLAIN_FILL_WORK; any other shape a whole element, a group nothing."""
    from frontend.scene import Color, Fill, Group, PathData, Shape, Stroke
    tri = PathData(np.array([0, 1, 1, 4], np.uint8), np.array([[0, 0], [4, 0], [0, 4]], float))
    fill = Shape(tri, fill=Fill(Color(1, 0, 0)))
    stroke = Shape(tri, stroke=Stroke(Color(0, 0, 1)))
    many = Group(children=[fill] * 20 + [stroke])
    nested = Group(children=[Group(children=[fill]), Group(children=[fill, stroke])])
    work = fp._work([many, nested, fill, stroke])
    assert work == pytest.approx([20 * fp.PLAIN_FILL_WORK + 1.0, 2 * fp.PLAIN_FILL_WORK + 1.0,
                                  fp.PLAIN_FILL_WORK, 1.0])
