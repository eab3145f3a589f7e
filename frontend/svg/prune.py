"""Empty groups out of a resolved scene tree.

Input: a `frontend.scene.Group`. Output: none; the tree is changed in place: every group
with neither children nor filters is dropped, children before parents, without recursion
(a document may nest 20,000 groups). frontend.svg.resolve prunes the whole tree and each
nested viewport; frontend.svg.effects prunes a clip path's or mask's content.
"""
from __future__ import annotations

from frontend.scene import Group


def groups_bottom_up(top: Group) -> list[Group]:
    """Every group of the tree under `top` (itself included), children before parents."""
    order, todo = [], [top]
    while todo:
        g = todo.pop()
        order.append(g)
        todo.extend(c for c in g.children if isinstance(c, Group))
    order.reverse()
    return order


def prune(top: Group) -> None:
    for g in groups_bottom_up(top):
        g.children = [c for c in g.children
                      if not isinstance(c, Group) or c.children or c.filters]
