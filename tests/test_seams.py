"""Seams between modules, read from the sources, and the blocks of a large canvas.

- No module of `frontend/` or `tilerast/` reaches into another module's private names: no
  `from m import _name` of a project module, no `x._name` on anything but `self` / `cls`
  unless the module itself defines `_name` (an attribute of its own class's objects). What
  a stage offers another is public and documented (e.g. frontend.flatten.Flattener's batch
  interface).
- No kernel takes 20 arguments or more: they come grouped in tuples of arrays.
- No module copies the values of tilerast.commands' enums and flags by hand: an int literal
  bound to a name of a member (OP_PUSH = 3 for Op.PUSH_LAYER) is a copy that an edit to the
  enum would leave behind.
- A canvas larger than one frame is drawn in blocks (frontend.blocks), each snapped in the
  canvas's own fixed point shifted by the block's whole-pixel origin: a shape far out and a
  shape across a block edge give the bytes of the same shape near the origin, and a vertex
  on a rounding tie snaps in a block as in the whole canvas.
"""
from __future__ import annotations

import ast
import math
from enum import IntEnum
from pathlib import Path

import numpy as np

import frontend.blocks as blocks
import tilerast.commands as commands
from frontend.api import render_svg
from tilerast.commands import CommandListBuilder, Rule
from tilerast.limits import FIXED_ONE, GUARD_PX
from tilerast.frame import prepare
from tilerast.render import RenderSettings, render_commands
from tilerast.viewport import Viewport

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("frontend", "tilerast")

# The public API of the standard library that happens to start with an underscore.
STDLIB_PUBLIC = {"_exit", "_replace", "_fields", "_asdict", "_make", "_fields_"}
# (module path, private name it may take from another module), each with its reason.
ALLOWED: set[tuple[str, str]] = set()


def _sources():
    for pkg in PACKAGES:
        for path in sorted((REPO / pkg).rglob("*.py")):
            yield path.relative_to(REPO).as_posix(), ast.parse(path.read_text(), str(path))


def _own_names(tree: ast.Module) -> set[str]:
    """Every name the module defines: functions, classes, methods, globals, and attributes
    it assigns on any object (self._x = ...)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            out.add(node.id)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            out.add(node.attr)
    return out


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _reach_ins(rel: str, tree: ast.Module) -> list[str]:
    own = _own_names(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            project = node.level > 0 or (node.module or "").split(".")[0] in PACKAGES
            found += [f"{rel}:{node.lineno}: from {'.' * node.level}{node.module or ''} "
                      f"import {a.name}" for a in node.names
                      if project and _private(a.name) and (rel, a.name) not in ALLOWED]
        elif isinstance(node, ast.Attribute) and _private(node.attr):
            base = node.value
            if isinstance(base, ast.Name) and base.id in ("self", "cls"):
                continue
            if node.attr in own or node.attr in STDLIB_PUBLIC or (rel, node.attr) in ALLOWED:
                continue
            found.append(f"{rel}:{node.lineno}: {ast.unparse(node)}")
    return found


def test_no_module_reaches_into_another_modules_private_names():
    found = [hit for rel, tree in _sources() for hit in _reach_ins(rel, tree)]
    assert not found, "private names used across modules:\n" + "\n".join(found)


def test_the_checker_sees_a_reach_in():
    """The walk above on two made-up modules: both kinds of reach-in are found, a module's
    own private attribute and the standard library's are not."""
    tree = ast.parse("from .curves import _NO_BOX\nimport os\n"
                     "def f(fl, other):\n    fl._local(1)\n    os._exit(0)\n"
                     "class A:\n    def __init__(self):\n        self._x = 1\n"
                     "    def same(self, o):\n        return o._x\n")
    assert [h.split(": ", 1)[1] for h in _reach_ins("frontend/x.py", tree)] == [
        "from .curves import _NO_BOX", "fl._local"]


def _member_names() -> dict[str, int]:
    """tilerast.commands' enum members and int flags, by the names a copy would take: the
    member's name and its first word (PUSH for PUSH_LAYER), a flag's last (REPEAT for
    IMAGE_REPEAT)."""
    names: dict[str, set] = {}
    for value in vars(commands).values():
        if isinstance(value, type) and issubclass(value, IntEnum) and value is not IntEnum:
            for m in value:
                for n in {m.name, m.name.split("_")[0]}:
                    names.setdefault(n, set()).add(int(m))
    for name, value in vars(commands).items():
        if name.isupper() and type(value) is int:
            for n in {name, name.split("_")[-1]}:
                names.setdefault(n, set()).add(value)
    return names


def _bound(node: ast.Assign):
    """(name, int) for each name a module-level assignment binds to an int literal: `A = 3`,
    or `A, B = range(1, 3)` (a run of enum values copied at once)."""
    for target in node.targets:
        v = node.value
        if isinstance(target, ast.Name) and isinstance(v, ast.Constant) and type(v.value) is int:
            yield target.id, v.value
        elif (isinstance(target, ast.Tuple) and isinstance(v, ast.Call)
              and isinstance(v.func, ast.Name) and v.func.id == "range"
              and all(isinstance(a, ast.Constant) for a in v.args)):
            values = range(*(a.value for a in v.args))
            yield from ((t.id, x) for t, x in zip(target.elts, values)
                        if isinstance(t, ast.Name))


def test_no_module_copies_the_command_enums_by_hand():
    names = _member_names()
    prefixes = ("OP_", "FLAG_", "PAINT_", "KIND_", "RULE_", "COMP_", "FILTER_")
    found = []
    for rel, tree in _sources():
        if rel == "tilerast/commands.py":
            continue
        for node in tree.body:
            if not isinstance(node, ast.Assign):
                continue
            for target, value in _bound(node):
                bare = target.lstrip("_")
                for p in prefixes:
                    bare = bare[len(p):] if bare.startswith(p) else bare
                if value in names.get(bare, ()):
                    found.append(f"{rel}:{node.lineno}: {target} = {value}")
    assert not found, "enum values copied by hand (import them from tilerast.commands):\n" \
        + "\n".join(found)


MAX_KERNEL_ARGS = 19


def test_no_kernel_takes_twenty_arguments():
    """A kernel of 20 arguments or more (stroke_batch._outlines took 28) takes them grouped:
    tuples of arrays, as stroke_batch's kernels do."""
    found = [f"{rel}:{node.lineno}: {node.name} ({len(node.args.args)} arguments)"
             for rel, tree in _sources() for node in ast.walk(tree)
             if isinstance(node, ast.FunctionDef)
             and any(isinstance(d, ast.Name) and d.id in ("njit", "njit_inline")
                     for d in node.decorator_list)
             and len(node.args.args) > MAX_KERNEL_ARGS]
    assert not found, "kernels with 20 or more arguments:\n" + "\n".join(found)


def _svg(width: int, height: int, body: str) -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}">'
            f'{body}</svg>').encode()


# a circle, a stroked curve and a translucent polygon around x, at coordinates that are not
# dyadic (moving them by whole pixels is not exact in float64)
SHAPES = ('<circle cx="{x}" cy="20.3" r="17.1" fill="#08f" fill-opacity="0.7"/>'
          '<path d="M{a} 5.1 C{x} 60.7 {x} -20.3 {b} 30.9" stroke="#c40" stroke-width="2.7" '
          'fill="none"/><polygon points="{a},38.7 {b},2.1 {x},39.3" fill="#0a0" '
          'opacity="0.5"/>')


def _around(x: float) -> str:
    return SHAPES.format(x=round(x + 0.3, 6), a=round(x - 40.7, 6), b=round(x + 41.1, 6))


def test_shapes_far_out_and_across_a_block_edge_are_the_shapes_near_the_origin():
    """At x = 500,000 (block 7 of a 600,000 px canvas, past the +-2^17 guard box) and
    across the edge between blocks 3 and 4: the bytes of the same shapes 300 px from the
    origin of a small canvas."""
    near = render_svg(_svg(600, 40, _around(300)), workers=1)
    assert near[..., 3].any()
    for x in (500_000, 4 * blocks.BLOCK):
        assert x > GUARD_PX
        far = render_svg(_svg(x + 300, 40, _around(x)), workers=1)
        assert np.array_equal(far[:, x - 300:], near), x
        assert not far[:, :x - 300, 3].any()


def _tie_case():
    """A canvas whose affine has a translation of many bits (scale 300), a block origin
    x0 = 128 and a world x whose canvas x (a*x + c*y + e, as setup computes it) is exactly a
    rounding tie of the fixed point past 256 px: folding the origin into the affine's
    translation in float64 (as blocks were drawn before) rounds e at 128's precision, not
    256's, and snaps that x one unit off. (viewport, x0, world x, canvas x), among a few
    candidate translations and ties."""
    x0, span = 128, 64 / 600   # 64 px see 2 * span world units: 300 px a unit
    for i in range(40):
        vp = Viewport(0.9 + i * 0.00137, span, span, 512, 64)
        m = vp.get_matrix()
        assert m.b == m.c == 0.0 and m.f == 0.0
        folded = blocks.BlockViewport(vp.cx, vp.cy, vp.span, 128, 64, x0, 0, m).get_matrix()
        for k in range(300, 310):
            for tie in (0.5, 1.5):   # ties that round down and up to even
                t = k + tie / FIXED_ONE
                near = [(t - m.e) / m.a]
                lo = hi = near[0]
                for _ in range(6):   # and its neighbours, a float64 step or a few away
                    lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
                    near += [lo, hi]
                wx = next((w for w in near if m.a * w + m.c * 0.0 + m.e == t), None)
                if wx is None:
                    continue
                canvas = int(np.rint(t * FIXED_ONE)) - x0 * FIXED_ONE
                moved = int(np.rint((folded.a * wx + folded.c * 0.0 + folded.e) * FIXED_ONE))
                if canvas != moved:
                    return vp, x0, wx, t
    raise AssertionError("no candidate tie rounds differently through a folded translation")


def test_a_block_is_the_canvas_snapped_and_moved_by_whole_pixels(monkeypatch):
    """A triangle from inside the block [128, 256) to a vertex on a rounding tie at x > 256
    (a FILL and the same as a PATH): the block's snapped vertices and edges are the whole
    canvas's, moved by the origin in integers, and blocks of 128 px draw the canvas's
    pixels."""
    vp, x0, wx, t = _tie_case()
    m = vp.get_matrix()
    xa = (150.0 - m.e) / m.a   # canvas x 150, in the block
    b = CommandListBuilder()
    tri = np.array([[xa, 2.0], [wx, 18.0], [xa, 18.0]]) / [1.0, m.d]   # canvas y 2 to 18
    b.fill(tri, np.array([[0, 1, 2]], np.int32), Rule.NONZERO, b.solid_paint((1, 0, 0, 1)))
    b.path(tri, np.array([[0, 1], [1, 2], [2, 0]], np.int32), Rule.NONZERO,
           b.solid_paint((0, 0, 1, 0.5)))
    cl = b.build()
    settings = RenderSettings(workers=1)
    whole = prepare(cl, vp, settings, {}).scene
    block = prepare(cl, blocks.BlockViewport(vp.cx, vp.cy, vp.span, 128, 64, x0, 0, m),
                    settings, {}).scene
    shift = np.array([x0, 0] * 3) * FIXED_ONE
    assert len(whole.tri_xy) == len(block.tri_xy) == 1
    assert np.array_equal(block.tri_xy + shift, whole.tri_xy)
    assert whole.tri_xy[0, 2] == np.rint(t * FIXED_ONE)   # the tie, snapped to even
    assert len(whole.edge_fx) == len(block.edge_fx) == 3
    assert np.array_equal(block.edge_fx.astype(np.int64) + shift[:4], whole.edge_fx)
    frame = render_commands(cl, vp, settings).image
    assert frame[..., 3].any()
    monkeypatch.setattr(blocks, "BLOCK", 128)
    assert np.array_equal(blocks.render_blocks(cl, vp, settings).image, frame)
