"""The CommandListBuilder's paints: colours in bulk, and the paints' array built from rows
that are a SOLID paint's colour alone, checked against numpy's own conversion of the full
records."""
from __future__ import annotations

import numpy as np

from tilerast.affine import Affine
from tilerast.commands import PAINT_DTYPE, CommandListBuilder, ImageFilter, PaintKind, Spread
from tilerast.gradient import gradient_ramp


def _full_record(row: tuple) -> tuple:
    if len(row) == 4:   # a SOLID paint's colour: the record it stands for
        return (PaintKind.SOLID, 0, row, -1, (1, 0, 0, 1, 0, 0), 0, (0, 0, 0))
    return row


def test_colours_in_bulk_get_the_ids_of_one_at_a_time():
    rng = np.random.default_rng(3)
    colours = [tuple(c) for c in rng.integers(0, 3, (200, 4)) / 2.0]   # many repeats
    one = CommandListBuilder()
    ids = [one.solid_paint(c) for c in colours]
    bulk = CommandListBuilder()
    assert bulk.solid_paints(colours[:50]) + bulk.solid_paints(colours[50:]) == ids
    assert len(set(ids)) == len(set(colours)) < len(colours)
    assert one.build().paints.tobytes() == bulk.build().paints.tobytes()


def test_the_paints_array_holds_every_kind_of_paint_in_order():
    b = CommandListBuilder()
    b.solid_paint((0.1, 0.2, 0.3, 0.4))
    ramp = gradient_ramp([(0.0, (1.0, 0.0, 0.0, 1.0)), (1.0, (0.0, 0.0, 1.0, 0.5))])
    b.gradient_paint(PaintKind.RADIAL, ramp, Affine.scale(2.0, 3.0), (0.5, 0.25, 0.1),
                     Spread.REFLECT, 0.7)
    b.solid_paints([(1, 0, 0, 1), (0.5, 0.5, 0.5, 0.25)])   # ints are colours too
    b.image_paint(np.zeros((2, 3, 4), np.uint8), Affine.translate(4.0, 5.0), 0.9,
                  ImageFilter.BILINEAR)
    other = CommandListBuilder()
    other.solid_paint((0.9, 0.8, 0.7, 0.6))
    other.gradient_paint(PaintKind.LINEAR, ramp, Affine(), (0.0, 0.0, 0.0), Spread.PAD, 1.0)
    b.extend(other.build())
    b.solid_paint((0.3, 0.3, 0.3, 1.0))
    got = b.build().paints
    want = np.array([_full_record(r) for r in b._paints], PAINT_DTYPE)
    assert got.tobytes() == want.tobytes()
    assert list(got["kind"]) == [PaintKind.SOLID, PaintKind.RADIAL, PaintKind.SOLID,
                                 PaintKind.SOLID, PaintKind.IMAGE, PaintKind.SOLID,
                                 PaintKind.LINEAR, PaintKind.SOLID]
    assert got["color"][2].tolist() == [1.0, 0.0, 0.0, 1.0]
    assert got["image"].tolist() == [-1, 0, -1, -1, 1, -1, 2, -1]


def test_draws_in_bulk_equal_fill_path_and_hairline_one_at_a_time():
    """indexed_draws with FILL, PATH and HAIRLINE draws interleaved gives the CommandList of
    fill(), path() and hairline() called for each in turn (points, rows, draws)."""
    from tilerast.commands import ALIASED, Op
    rng = np.random.default_rng(7)
    draws = []   # (op, points, rows, rule, flags, paint, alpha)
    for i in range(12):
        op = (Op.FILL, Op.PATH, Op.HAIRLINE)[i % 3]
        n = 3 + i % 4
        pts = rng.random((n, 2)) * 50
        if op == Op.FILL:
            rows = np.array([[0, 1, 2]] * (1 + i % 2), np.int32)
        elif op == Op.PATH:
            rows = np.stack([np.arange(n), (np.arange(n) + 1) % n], axis=1).astype(np.int32)
        else:
            rows = np.stack([np.arange(n - 1), np.arange(1, n)], axis=1)   # int64, as pairs
        rule = 0 if op == Op.HAIRLINE else i % 2   # a hairline has no fill rule: 0
        draws.append((int(op), pts, rows, rule, ALIASED if i % 5 == 0 else 0, i % 4,
                      0.25 + 0.05 * i if op == Op.HAIRLINE else 1.0))
    one = CommandListBuilder()
    for op, pts, rows, rule, flags, paint, alpha in draws:
        if op == Op.FILL:
            one.fill(pts, rows, rule, paint, flags)
        elif op == Op.PATH:
            one.path(pts, rows, rule, paint, flags)
        else:
            one.hairline(pts, rows, paint, alpha, flags)
    bulk = CommandListBuilder()

    def rows_of(o, width):
        got = [d[2] for d in draws if d[0] == o]
        return np.concatenate(got) if got else np.zeros((0, width), np.int32)

    bulk.indexed_draws(np.array([d[0] for d in draws], np.uint8),
                       np.concatenate([d[1] for d in draws]),
                       np.array([len(d[1]) for d in draws]), np.array([len(d[2]) for d in draws]),
                       rows_of(int(Op.PATH), 2), rows_of(int(Op.FILL), 3),
                       [d[3] for d in draws], [d[4] for d in draws], [d[5] for d in draws],
                       rows_of(int(Op.HAIRLINE), 2), [d[6] for d in draws])
    a, b = one.build(), bulk.build()
    for name in ("points", "triangles", "segments", "edges", "draws"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), name
    assert len(a.draws) == 12
