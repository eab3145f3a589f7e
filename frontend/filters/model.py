"""The filter scene description: what a `filter` property means, resolved to user units.

Input: nothing (plain data classes). Output: `Filter`, built by `frontend.svg.filter_parse`
and stored in `frontend.scene.Group.filters`; read by `frontend.filters.chain`.

What a Filter guarantees (so that the primitives never see SVG syntax):
- `rect` is the filter region in the filtered group's user space (filterUnits applied,
  objectBoundingBox already mapped through the group's bounding box); width, height > 0.
- Every primitive has its subregion `rect` in the same space, `inputs` naming
  "SourceGraphic", "SourceAlpha" or the `result` of an earlier primitive of the same
  filter (unknown names are already replaced by the previous result, as usvg does), and
  `linear` for color-interpolation-filters = linearRGB.
- `params` hold numbers in user units (primitiveUnits=objectBoundingBox already scaled)
  and colours as straight sRGB `(r, g, b, a)` floats; what each kind reads is listed in
  `frontend.filters.chain.PRIMITIVES`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

SOURCE_GRAPHIC = "SourceGraphic"
SOURCE_ALPHA = "SourceAlpha"

Rect = tuple  # (x, y, width, height) in user units


@dataclass(frozen=True)
class Primitive:
    kind: str                  # a key of frontend.filters.chain.PRIMITIVES
    rect: Rect                 # the primitive subregion
    inputs: tuple = ()         # input names, in the primitive's order (in, in2, ...)
    result: str = ""
    linear: bool = True        # color-interpolation-filters: linearRGB (else sRGB)
    params: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Filter:
    rect: Rect
    primitives: tuple          # of Primitive, at least one
