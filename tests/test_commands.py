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
