"""A parsed document whose resolve walk has not run yet: a Scene resolved on first use, or
run by run while it is flattened in parts.

Input: the normalised root element (frontend.svg.parse), a resolver of it whose walk has
not run (frontend.svg.resolve.document_resolver) and the warnings list the resolver appends
to. Output: a `DeferredScene`: a `frontend.scene.Scene` whose width, height and warnings
are there at once (the size is the root's, as the walk finds it: resolve.intrinsic_size)
and whose `root` is resolved by the whole walk when first asked for. Or, before that:
`runs(n)` -> the cut of frontend.svg.cuts (None: no cut), and for each of its runs,
`resolve_run(cut.skip(i))` -> the root Group of what it draws, under every group above it;
the runs' draws, one after the other, are the whole document's. `warn` notes a warning
(once, as the walk does; `noted` / `forget_since` start a run afresh), `use_nodes` counts
the <use> copies resolved so far (the walk stops at resolve.MAX_USE_NODES), `release()`
frees the resolver, after which the scene has no root to give.
"""
from __future__ import annotations

from frontend.scene import Group, Scene

from . import resolve
from .cuts import cut_runs


class DeferredScene(Scene):
    def __init__(self, element, resolver, warnings: list[str]):
        w, h, _ = resolve.intrinsic_size(element)
        self.width, self.height, self.warnings = float(w), float(h), warnings
        self.element = element
        self.resolver = resolver
        self.resolved: Group | None = None

    @property
    def root(self) -> Group:
        if self.resolved is None:
            if self.resolver is None:
                raise RuntimeError("this scene was resolved in parts: it cannot be resolved again")
            self.resolver.use_nodes = 0   # the whole walk, whatever runs came before
            self.resolved = self.resolver.run(self.element).root
            self.release()
        return self.resolved

    def runs(self, n: int):
        """The cut into about `n` runs (a frontend.svg.cuts.Cut); None where there is none,
        or the root is resolved already."""
        if self.resolved is not None:
            return None
        if self.resolver is None:
            raise RuntimeError("this scene was resolved in parts: it cannot be resolved again")
        return cut_runs(self.element, self.resolver.sheet, n)

    def resolve_run(self, skip: frozenset) -> Group:
        return self.resolver.run(self.element, skip).root

    def warn(self, msg: str) -> None:
        self.resolver.warn(msg)

    def noted(self) -> frozenset:
        """The messages warned so far (each is warned once)."""
        return frozenset(self.resolver.warned)

    def forget_since(self, noted: frozenset) -> None:
        """Warn again what was warned after `noted`: a run taken after another by the same
        process notes all of its own warnings."""
        self.resolver.warned = set(noted)

    @property
    def use_nodes(self) -> int:
        return self.resolver.use_nodes

    @use_nodes.setter
    def use_nodes(self, n: int) -> None:
        self.resolver.use_nodes = n

    @staticmethod
    def copies_exceeded(n: int) -> bool:
        """Whether `n` <use> copies are more than the walk resolves."""
        return n > resolve.MAX_USE_NODES

    def release(self) -> None:
        if self.resolver is not None:
            self.resolver.close()
            self.resolver = None
