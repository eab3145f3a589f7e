"""frontend.flatten.paint_count, which decides whether a translucent group needs a layer,
against a naive recursive count, on random trees (shared subtrees among them)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from frontend.flatten import paint_count
from frontend.scene import Group, Image, PathData, Shape

PAINT = object()   # paint_count looks only at whether a fill or a stroke is there
IMAGE = Image(np.zeros((1, 1, 4), np.uint8), (0, 0, 1, 1), (0, 0, 1, 1))
LEAVES = st.sampled_from([Shape(PathData.empty(), fill=PAINT),
                          Shape(PathData.empty(), stroke=PAINT),
                          Shape(PathData.empty(), fill=PAINT, stroke=PAINT),
                          Shape(PathData.empty()), IMAGE])
TREES = st.recursive(LEAVES, lambda kids: st.lists(kids, max_size=4).map(Group), max_leaves=40)


def _naive(node) -> int:
    if isinstance(node, Group):
        return sum(_naive(c) for c in node.children)
    if isinstance(node, Shape):
        return (node.fill is not None) + (node.stroke is not None)
    return 1


def _groups(node) -> list:
    if not isinstance(node, Group):
        return []
    return [node] + [g for c in node.children for g in _groups(c)]


@settings(max_examples=300, deadline=None)
@given(TREES, st.randoms(use_true_random=False))
def test_paint_count_is_the_naive_count_capped_at_two(tree, rnd):
    root = Group([tree, tree]) if rnd.random() < 0.3 else Group([tree])   # shared subtree
    groups = _groups(root)
    known: dict = {}
    for g in rnd.sample(groups, len(groups)):   # asked in any order, the memo stays right
        assert paint_count(g, known) == min(_naive(g), 2)
