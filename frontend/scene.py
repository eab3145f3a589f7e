"""The scene: what an SVG document means, fully resolved. The contract between the SVG
reader (`frontend.svg`) and the flattener (`frontend.flatten`).

Input: nothing (these are plain data classes). Output: a `Scene`, built by
`frontend.svg.load_scene`, read by `frontend.flatten.flatten_scene`.

What a Scene guarantees (so that the flattener never sees SVG syntax):
- Every length is a number in user units; percentages, em, mm, ... are resolved.
- Every `use` is replaced by a copy of what it references; `defs`, `display:none`,
  `visibility:hidden` elements and elements with nothing to paint are gone.
- Every transform is an `Affine` relative to the parent node; the root `Group`'s
  transform maps the root user space (after viewBox and preserveAspectRatio) to the
  canvas, whose size is `Scene.width` x `Scene.height` pixels at scale 1.
- Paths hold only absolute MOVE / LINE / QUAD / CUBIC / CLOSE; arcs are cubics already;
  rect, circle, ellipse, line, polyline and polygon are paths.
- A paint is a `Color`, a `LinearGradient`, a `RadialGradient` or a `Pattern`. Colours are straight
  (non-premultiplied) sRGB floats in 0..1, with the colour's own alpha in `a`;
  `fill-opacity` / `stroke-opacity` are folded into `Fill.opacity` / `Stroke.opacity`,
  `currentColor` and `inherit` are resolved, url() references and their fallbacks too.
- A gradient has at least two stops `(offset, Color)`, offsets in 0..1 and non-decreasing,
  stop-opacity folded into the colour's alpha; its geometry is in gradient space and its
  `transform` maps gradient space to the shape's user space (gradientTransform, and for
  objectBoundingBox units the box of the shape's fill geometry). It is never degenerate: a
  linear gradient has p1 != p2 and a radial one r > 0 (else it is the last stop's Color).
- `opacity` on an element becomes a `Group` with that opacity around it (group opacity:
  composited as one layer), never a field of a shape.
- A nested <svg> viewport that clips becomes a `Group` with `clip` set.
- A `filter` becomes a `Group` with `filters` (frontend/filters/model.py says what they
  guarantee) around the element; such a group is kept even when it has no children.
- `clip-path`, `mask`, `mix-blend-mode` and `isolation` are fields of a `Group` that
  holds the element (its transform on the Group): a `ClipPath` or `Mask` whose
  objectBoundingBox units are kept as flags (the box is the Group's content's, found when
  it is flattened); an element whose clip-path or mask reference is invalid is gone.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from tilerast.affine import Affine
from tilerast.commands import Spread


class Verb(IntEnum):
    """Path verbs and how many points of `PathData.points` each consumes."""
    MOVE = 0   # 1 point
    LINE = 1   # 1 point
    QUAD = 2   # 2 points: control, end
    CUBIC = 3  # 3 points: control 1, control 2, end
    CLOSE = 4  # 0 points


VERB_POINTS = {Verb.MOVE: 1, Verb.LINE: 1, Verb.QUAD: 2, Verb.CUBIC: 3, Verb.CLOSE: 0}


@dataclass(frozen=True)
class PathData:
    """A path as verbs and points (as in skia's SkPath). Every subpath starts with MOVE."""
    verbs: np.ndarray   # (n,) uint8 of Verb values
    points: np.ndarray  # (m, 2) float64, absolute user-space coordinates

    @staticmethod
    def empty() -> "PathData":
        return PathData(np.zeros(0, np.uint8), np.zeros((0, 2), np.float64))

    def is_empty(self) -> bool:
        return len(self.verbs) == 0


@dataclass(frozen=True)
class Color:
    r: float
    g: float
    b: float
    a: float = 1.0


class FillRule(IntEnum):
    NONZERO = 0
    EVENODD = 1


class LineCap(IntEnum):
    BUTT = 0
    ROUND = 1
    SQUARE = 2


class LineJoin(IntEnum):
    MITER = 0
    ROUND = 1
    BEVEL = 2
    MITER_CLIP = 3  # SVG 2; drawn as a miter clipped at the miter limit


@dataclass(frozen=True)
class LinearGradient:
    """t runs from 0 at (x1, y1) to 1 at (x2, y2), constant across that direction."""
    x1: float
    y1: float
    x2: float
    y2: float
    stops: tuple          # ((offset, Color), ...)
    spread: Spread = Spread.PAD
    transform: Affine = Affine()   # gradient space -> the shape's user space


@dataclass(frozen=True)
class RadialGradient:
    """The two-circle gradient of SVG 2: t = 0 on the focal circle (fx, fy, fr), t = 1 on
    the end circle (cx, cy, r), the circles in between interpolated."""
    cx: float
    cy: float
    r: float
    fx: float
    fy: float
    fr: float
    stops: tuple
    spread: Spread = Spread.PAD
    transform: Affine = Affine()


@dataclass(eq=False)
class Pattern:
    """A tile of scene nodes repeated over the plane: `root` is drawn in tile space, whose
    origin is the tile's top-left corner; the tile is `rect` = (x, y, w, h) in pattern
    space (w, h > 0) and `transform` maps pattern space to the shape's user space
    (patternTransform; objectBoundingBox units are already applied). frontend.pattern
    renders the tile once per frame and repeats it as an image."""
    root: "Group"
    rect: tuple
    transform: Affine = Affine()


Paint = Color | LinearGradient | RadialGradient | Pattern


@dataclass(frozen=True)
class Fill:
    paint: Paint
    opacity: float = 1.0
    rule: FillRule = FillRule.NONZERO


@dataclass(frozen=True)
class Stroke:
    paint: Paint
    width: float = 1.0
    opacity: float = 1.0
    cap: LineCap = LineCap.BUTT
    join: LineJoin = LineJoin.MITER
    miter_limit: float = 4.0
    dashes: tuple | None = None   # user-unit dash lengths, an even count (frontend.dash)
    dash_offset: float = 0.0


@dataclass
class Shape:
    """A path painted with fill, then stroke (SVG's default paint order)."""
    path: PathData
    fill: Fill | None = None
    stroke: Stroke | None = None
    transform: Affine = Affine()
    antialias: bool = True      # False for shape-rendering: crispEdges / optimizeSpeed
    point: bool = False         # a zero-size <rect>: the one-pixel point of the assignment
    id: str = ""


@dataclass
class Image:
    """A raster image. `rect` = (x, y, w, h) in user units is where the whole image lands
    (preserveAspectRatio already applied); `clip` = (x, y, w, h) is the viewport it is
    clipped to (equal to `rect` unless `slice` made the image overflow)."""
    pixels: np.ndarray          # (h, w, 4) uint8, straight sRGB RGBA
    rect: tuple[float, float, float, float]
    clip: tuple[float, float, float, float]
    transform: Affine = Affine()
    smooth: bool = True         # False for image-rendering: optimizeSpeed / pixelated
    id: str = ""


@dataclass
class ClipPath:
    """A <clipPath>: the union of its children's fills (Shapes filled opaque by their
    clip-rule, or Groups with a clip_path of their own), in the clipped group's user space
    times `transform` (times the group's content box first when `bbox_units`), intersected
    with `clip_path` (the clipPath's own clip-path, in the group's user space)."""
    children: list
    transform: Affine = Affine()
    bbox_units: bool = False
    clip_path: "ClipPath | None" = None


@dataclass
class Mask:
    """A <mask>: `content` drawn inside `rect` (x, y, w, h; fractions of the content box
    when `bbox_units`) in the masked group's user space (scaled to the box first when
    `content_bbox_units`); its luminance (or its alpha, `alpha`) multiplies the group, as
    does the mask's own `mask`."""
    content: "Group"
    rect: tuple[float, float, float, float]
    bbox_units: bool = True
    content_bbox_units: bool = False
    alpha: bool = False
    mask: "Mask | None" = None


@dataclass
class Group:
    children: list = field(default_factory=list)   # of Group | Shape | Image
    transform: Affine = Affine()
    opacity: float = 1.0
    clip: tuple[float, float, float, float] | None = None  # (x, y, w, h) in the group's own units
    id: str = ""
    filters: tuple = ()   # of frontend.filters.model.Filter, applied in order before opacity
    clip_path: ClipPath | None = None
    mask: Mask | None = None
    blend: int = 0          # a tilerast.commands.Composite blend mode (0: normal)
    isolate: bool = False
    # the object bounding box (x0, y0, x1, y1) when it is not the children's: text's, from
    # the font metrics (usvg's text bounding box), for filters in bbox units
    bbox: tuple | None = None


@dataclass
class Scene:
    width: float    # canvas size in px at scale 1
    height: float
    root: Group
    warnings: list[str] = field(default_factory=list)
