"""Resolving and flattening in parts (frontend.resolve_parallel, frontend.svg.cuts) gives the
serial CommandList and the serial warnings in the serial order, on documents built to hit
each cut rule: an effect group where the even cut would fall (kept whole), wrappers nested
three deep (opened), <use> of elements in another run and of an opened wrapper, CSS rules,
warnings of the walk and of the flatten in several runs, a child that raises, dies or
hangs, and
<use> copies that pass the walk's budget across runs."""
from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

import frontend.flatten_parallel as fp
import frontend.resolve_parallel as rp
from frontend.flatten import FOLDED_DEEP, flatten_scene
from frontend.svg import cuts, load_scene, resolve
from frontend.svg.deferred import DeferredScene
from tests.test_flatten_parallel import _same

SCENES = Path(__file__).resolve().parents[2] / "shared" / "bench-scenes"
SVG = '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" ' \
      'width="400" height="300">'


def _shapes(n: int, seed: int, ids: str = "") -> str:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        x, y = rng.random(2) * 380
        idattr = f' id="{ids}{i}"' if ids else ""
        kind = i % 4
        if kind == 0:
            out.append(f'<rect{idattr} x="{x:.1f}" y="{y:.1f}" width="9" height="7" '
                       f'fill="#{i % 4096:03x}"/>')
        elif kind == 1:
            out.append(f'<circle{idattr} cx="{x:.1f}" cy="{y:.1f}" r="5" fill="none" '
                       f'stroke="#0{i % 100:02d}" stroke-width="1.5"/>')
        elif kind == 2:
            out.append(f'<path{idattr} d="M{x:.1f} {y:.1f} q 9 -12 18 0 z" fill="url(#gr)" '
                       'fill-opacity="0.6"/>')
        else:
            out.append(f'<g{idattr} transform="rotate({i % 90} {x:.1f} {y:.1f})" opacity="0.5">'
                       f'<rect x="{x:.1f}" y="{y:.1f}" width="6" height="6" fill="red"/>'
                       f'<rect x="{x + 2:.1f}" y="{y:.1f}" width="6" height="6" fill="blue"/></g>')
    return "".join(out)


DEFS = ('<defs><linearGradient id="gr"><stop offset="0" stop-color="#fc0"/>'
        '<stop offset="1" stop-color="#09f"/></linearGradient></defs>')


@pytest.fixture
def forks(monkeypatch, forked_pids):
    """The pids forked, and a cut from 200 elements on."""
    monkeypatch.setattr(cuts, "MIN_CUT_ELEMENTS", 200)
    return forked_pids


def _compare(svg: str | bytes, workers: int = 2):
    data = svg.encode() if isinstance(svg, str) else svg
    serial_scene, parts_scene = load_scene(data), load_scene(data, parts=workers)
    assert isinstance(parts_scene, DeferredScene)
    serial = flatten_scene(serial_scene, 2.0)
    parts = flatten_scene(parts_scene, 2.0, workers=workers)
    _same(serial, parts)
    assert parts_scene.warnings == serial_scene.warnings
    return serial_scene.warnings


def _units_of(svg: str, parts: int = 2):
    """The scene and the skip sets of its runs (None: not cut), as a flatten on `parts`
    processes cuts it."""
    scene = load_scene(svg.encode(), parts=parts)
    cut = scene.runs(rp.RUNS_PER_PROCESS * parts)
    return scene, None if cut is None else [cut.skip(i) for i in range(len(cut))]


@pytest.mark.parametrize("workers", [2, 3])
def test_an_effect_group_where_the_even_cut_falls_is_kept_whole(forks, workers):
    svg = (SVG + DEFS + _shapes(150, 1) + '<g id="fx" opacity="0.7">' + _shapes(200, 2) + "</g>"
           + _shapes(150, 3) + "</svg>")
    scene, runs = _units_of(svg, workers)
    fx = scene.element.find("g[@id='fx']")
    inside = set(fx)
    assert runs is not None and sum(fx not in skip for skip in runs) == 1
    assert all(not (skip & inside) for skip in runs)   # its children are no units
    _compare(svg, workers)
    assert len(forks) == workers - 1


def test_wrappers_nested_three_deep_are_opened(forks):
    inner = _shapes(400, 4)
    svg = (SVG + DEFS + '<rect width="400" height="300" fill="#eee"/>'
           '<g transform="translate(3 4)"><g fill="green" transform="scale(0.9)">'
           f'<g id="w3" transform="rotate(3)">{inner}</g></g></g></svg>')
    scene, runs = _units_of(svg)
    w3 = scene.element.find(".//g[@id='w3']")
    assert runs is not None and all(set(w3) & skip for skip in runs)
    _compare(svg)
    assert len(forks) == 1


def test_use_of_elements_in_another_run_and_of_an_opened_wrapper(forks):
    first, second = _shapes(300, 5, "a"), _shapes(300, 6, "b")
    svg = (SVG + DEFS + f'<g id="wrap" transform="translate(1 2)">{first}'
           '<use xlink:href="#b297" x="30"/><use href="#b10" x="-20" y="5"/>'
           f'{second}<use href="#a1" x="40"/><use href="#a3" y="-9"/></g>'
           '<use href="#wrap" transform="scale(0.5)" opacity="0.5"/>'
           '<use href="#missing"/></svg>')
    warnings = _compare(svg)
    assert "<use> reference '#missing' not found" in warnings
    assert len(forks) == 1


def test_css_rules_in_both_runs(forks):
    style = ('<style>.red { fill: #c00 } #wrap > rect:nth-child(2n) { stroke: blue; '
             'stroke-width: 2 } g.soft { opacity: 0.4 } circle { stroke-dasharray: 3 1 }</style>')
    body = _shapes(500, 7).replace('<rect x', '<rect class="red" x', 120)
    svg = (SVG + style + DEFS + f'<g id="wrap">{body}<g class="soft">{_shapes(40, 8)}</g></g>'
           '</svg>')
    _compare(svg)
    assert len(forks) == 1


def test_warnings_of_the_walk_and_the_flatten_in_several_runs(forks):
    bad = ('<rect width="5" height="5" transform="rotate(x)"/>'   # an invalid transform
           '<foreignObject width="5" height="5"/>'                 # not drawn, warned once
           '<use href="#nowhere{0}"/>')
    deep = '<g opacity="0.9"><rect width="5" height="5"/>' * 40 + "</g>" * 40
    dashed = ('<path d="M0 10 L400 10" stroke="black" stroke-width="2" '
              'stroke-dasharray="0.0001"/>')
    parts = [_shapes(200, 9) + bad.format(1) + dashed, _shapes(200, 10) + bad.format(2) + deep,
             _shapes(200, 11) + bad.format(3) + dashed]
    svg = SVG + DEFS + "".join(parts) + "</svg>"
    warnings = _compare(svg, 3)
    assert warnings[-1] == FOLDED_DEEP
    assert [w for w in warnings if "nowhere" in w] == [
        f"<use> reference '#nowhere{k}' not found" for k in (1, 2, 3)]
    assert sum("foreignObject" in w for w in warnings) == 1
    assert sum("dash pattern" in w for w in warnings) == 2
    assert len(forks) == 2


def test_a_warning_of_several_runs_taken_by_one_child_comes_where_it_first_does(forks):
    late = "".join(_shapes(60, 30 + k) + f'<use href="#late{k}"/><foreignObject/>'
                   for k in range(6))
    warnings = _compare(SVG + DEFS + _shapes(400, 29) + late + "</svg>")
    assert warnings[:2] == ["<use> reference '#late0' not found",
                            "<foreignObject> is not supported: it is not drawn"]
    assert len(forks) == 1


@pytest.mark.parametrize("how", ["raises", "dies", "hangs"])
def test_a_child_that_fails_has_its_run_done_by_the_parent(forks, monkeypatch, how):
    parent = os.getpid()
    real = rp._resolve_and_flatten

    def failing_in_children(*a):
        if os.getpid() != parent:
            if how == "dies":
                os._exit(3)
            if how == "hangs":   # ended after the wait, its run done by the parent
                time.sleep(600)
            raise RuntimeError("the child fails")
        return real(*a)

    monkeypatch.setattr(rp, "_resolve_and_flatten", failing_in_children)
    monkeypatch.setattr(fp, "HANG_GUARD_S", 1.0)
    monkeypatch.setattr(fp, "HANG_FACTOR", 1.0)
    svg = SVG + DEFS + _shapes(300, 12) + '<use href="#nothing"/>' + _shapes(300, 13) + "</svg>"
    assert "<use> reference '#nothing' not found" in _compare(svg, 3)
    assert len(forks) == 2


def test_use_copies_past_the_budget_stop_where_the_whole_walk_stops(forks, monkeypatch):
    monkeypatch.setattr(resolve, "MAX_USE_NODES", 150)
    sym = '<g id="many">' + '<rect width="2" height="2" fill="teal"/>' * 20 + "</g>"
    uses = "".join(f'<use href="#many" x="{3 * k}"/>' for k in range(4))
    svg = SVG + DEFS + sym + (_shapes(150, 14) + uses) * 3 + "</svg>"
    warnings = _compare(svg, 3)
    assert sum("exceed 150" in w for w in warnings) == 1


def test_documents_with_images_text_or_filters_and_lopsided_ones_are_not_cut(forks):
    body = _shapes(400, 15)
    for extra in ('<text x="5" y="9">hi</text>', '<filter id="f"><feFlood/></filter>',
                  '<rect width="5" height="5" style="filter: blur(2px)"/>',
                  '<image width="5" height="5" href="none.png"/>',
                  '<s:pattern xmlns:s="http://www.w3.org/2000/svg" id="p"/>'):
        scene = load_scene((SVG + DEFS + body + extra + "</svg>").encode(), parts=2)
        assert not isinstance(scene, DeferredScene), extra
    _, runs = _units_of(SVG + DEFS + '<rect width="5" height="5"/>'
                        f'<g opacity="0.5">{body}</g></svg>')
    assert runs is None   # one unit holds almost all
    assert not forks
    # one process, or too few elements: resolved at once, as ever
    assert not isinstance(load_scene((SVG + body + "</svg>").encode(), parts=1), DeferredScene)
    assert not isinstance(load_scene((SVG + _shapes(40, 16) + "</svg>").encode(), parts=2),
                          DeferredScene)


def test_runs_weigh_about_the_same_and_paths_weigh_by_their_data():
    d = "M0 0" + " l 1 2" * 200
    long_path = f'<path d="{d}" fill="red"/>'
    scene, runs = _units_of(SVG + _shapes(1500, 17) + long_path * 20 + "</svg>")
    weights = [cuts._weigh(u) for u in scene.element]
    assert max(weights) == pytest.approx(1 + len(d) / cuts.PATH_BYTES)
    each = [sum(w for u, w in zip(scene.element, weights) if u not in skip) for skip in runs]
    assert len(runs) == 2 * rp.RUNS_PER_PROCESS
    assert each == pytest.approx([sum(weights) / len(runs)] * len(runs), abs=max(weights))


def test_runs_are_taken_once_from_both_ends():
    claims = rp.Claims(5)
    try:
        assert [claims.take(True), claims.take(False), claims.take(False), claims.take(True),
                claims.take(True), claims.take(True), claims.take(False)] == [
                    0, 4, 3, 1, 2, None, None]
    finally:
        claims.close()


def test_a_starved_child_takes_fewer_runs(forks, monkeypatch):
    """A child that is slow to start leaves the parent more runs (here all: it is not waited
    for); the result is the same."""
    parent = os.getpid()
    real_child, real_run = rp._child_runs, rp._resolve_and_flatten
    by_parent = []

    def slow_child(*a):
        if os.getpid() != parent:
            time.sleep(1.0)
        return real_child(*a)

    def counted(*a):
        if os.getpid() == parent:
            by_parent.append(a[2])
        return real_run(*a)

    monkeypatch.setattr(rp, "_child_runs", slow_child)
    monkeypatch.setattr(rp, "_resolve_and_flatten", counted)
    monkeypatch.setattr(rp, "receive_part", lambda *a: pytest.fail("waited for the child"))
    svg = SVG + DEFS + _shapes(600, 20) + "</svg>"
    _compare(svg)
    assert len(forks) == 1
    assert len(by_parent) == 2 * rp.RUNS_PER_PROCESS   # the parent took them all


@pytest.mark.parametrize("name", ["e_xform", "c_strokes2k"])
def test_bench_scenes_in_parts(name):
    data = (SCENES / f"{name}.svg").read_bytes()
    assert load_scene(data, parts=2).runs(2) is not None
    _compare(data)


def test_the_api_renders_the_same_pixels_and_warnings_in_parts(forks):
    from frontend.api import render_file
    from tilerast.render import RenderSettings
    svg = (SVG + DEFS + '<g transform="translate(2 3)">' + _shapes(300, 18)
           + '<use href="#missing"/>' + _shapes(300, 19) + "</g></svg>").encode()
    one = render_file(svg, width=160, settings=RenderSettings(sample_rate=2, workers=1))
    assert not forks
    two = render_file(svg, width=160, settings=RenderSettings(sample_rate=2, workers=2))
    assert len(forks) == 1
    assert np.array_equal(one.image, two.image)
    assert one.warnings == two.warnings == ["<use> reference '#missing' not found"]


def test_a_process_keeps_its_runs_trees_till_the_flatten_ends(forks, monkeypatch):
    """The flattener caches by group id (flatten.paint_count): a later run's group must never
    get the id of an earlier run's freed one."""
    import weakref

    import frontend.flatten as fl
    real, seen, reused = fl.paint_count, {}, []

    def watched(group, known):
        old = seen.get(id(group))
        if old is not None and old() is not group:
            reused.append(id(group))
        seen[id(group)] = weakref.ref(group)
        return real(group, known)

    monkeypatch.setattr(fl, "paint_count", watched)
    monkeypatch.setattr(rp, "RUNS_PER_PROCESS", 6)
    svg = SVG + DEFS + _shapes(800, 21) + "</svg>"
    _compare(svg)
    assert len(seen) > 100 and not reused
