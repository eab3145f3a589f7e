"""Binning: which primitives touch which screen tile, in draw order.

Input: a `SetupScene`, the screen size, the tile size and the sample rate. Output: `Bins`,
three CSR lists over tiles (row-major tile ids, `tiles_x = ceil(W / T)`):
- `tri_off` / `tri_ids`: triangle entries `tri * 2 + full`, ascending (so in draw order);
  `full` = every sample of the tile is inside the triangle (the tile adds its winding once,
  without touching pixels). Triangles that miss all samples of a tile are not listed.
- `seg_off` / `seg_ids`: hairline segments whose pixel box meets the tile.
- `layer_off` / `layer_ids`: PUSH_LAYER / POP_LAYER draw ids whose group box meets the tile.
- `path_off` / `path_ent` and the `ent_*` arrays: PATH draws' entries (tilerast.bin_path).
A tile with no entry costs nothing but its resolve of the background. With clipped or
masked layers, entries that cannot change a pixel are dropped (tilerast.mask_bins).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .bin_path import bin_paths
from .commands import Op, PaintKind
from .jit import njit
from .mask_bins import cull_bins, has_masks
from .raster_tri import classify_triangle_tile, triangle_edges

# plain ints: numpy compares an array with an IntEnum member 5-6x slower than with an int
_PUSH, _POP, _PATH = int(Op.PUSH_LAYER), int(Op.POP_LAYER), int(Op.PATH)
_SOLID = int(PaintKind.SOLID)


class Bins(NamedTuple):
    tri_off: np.ndarray
    tri_ids: np.ndarray
    seg_off: np.ndarray
    seg_ids: np.ndarray
    layer_off: np.ndarray
    layer_ids: np.ndarray
    path_off: np.ndarray
    path_ent: np.ndarray
    ent_draw: np.ndarray
    ent_backdrop: np.ndarray
    ent_eoff: np.ndarray
    ent_edges: np.ndarray


@njit
def _allocate(counts, ntiles):
    """After the counting pass: offsets from counts (in place), the id array, and a write
    cursor per tile for the filling pass."""
    for i in range(ntiles):
        counts[i + 1] += counts[i]
    return np.empty(counts[ntiles], np.int32), counts[:ntiles].copy()


@njit
def _bin_triangles(tri_xy, tri_bbox, n, tile_size, width, height, tiles_x, ntiles):
    counts = np.zeros(ntiles + 1, np.int64)
    ids = np.empty(0, np.int32)
    cursor = np.empty(0, np.int64)
    edges = np.empty((3, 3), np.int64)
    nt = tri_xy.shape[0]
    for pass_ in range(2):
        if pass_ == 1:
            ids, cursor = _allocate(counts, ntiles)
        for t in range(nt):
            if not triangle_edges(tri_xy[t], n, edges):
                continue
            bx0, by0, bx1, by1 = tri_bbox[t, 0], tri_bbox[t, 1], tri_bbox[t, 2], tri_bbox[t, 3]
            for ty in range(by0 // tile_size, (by1 - 1) // tile_size + 1):
                y0 = max(ty * tile_size, by0)
                y1 = min((ty + 1) * tile_size, by1)
                for tx in range(bx0 // tile_size, (bx1 - 1) // tile_size + 1):
                    x0 = max(tx * tile_size, bx0)
                    x1 = min((tx + 1) * tile_size, bx1)
                    cls = classify_triangle_tile(edges, n, x0, y0, x1, y1)
                    if cls == 0:
                        continue
                    tile = ty * tiles_x + tx
                    if cls == 2:
                        # "full" must mean the whole tile, not just the part in the bbox
                        tx0 = tx * tile_size
                        ty0 = ty * tile_size
                        full = classify_triangle_tile(edges, n, tx0, ty0,
                                                      min(tx0 + tile_size, width),
                                                      min(ty0 + tile_size, height)) == 2
                    else:
                        full = False
                    if pass_ == 0:
                        counts[tile + 1] += 1
                    else:
                        ids[cursor[tile]] = t * 2 + (1 if full else 0)
                        cursor[tile] += 1
    return counts, ids


@njit
def _bin_boxes(bbox, keep, tile_size, tiles_x, ntiles):
    """CSR of the indices i (keep[i]) whose pixel box meets each tile, ascending."""
    counts = np.zeros(ntiles + 1, np.int64)
    ids = np.empty(0, np.int32)
    cursor = np.empty(0, np.int64)
    m = bbox.shape[0]
    for pass_ in range(2):
        if pass_ == 1:
            ids, cursor = _allocate(counts, ntiles)
        for i in range(m):
            if not keep[i] or bbox[i, 0] >= bbox[i, 2] or bbox[i, 1] >= bbox[i, 3]:
                continue
            for ty in range(bbox[i, 1] // tile_size, (bbox[i, 3] - 1) // tile_size + 1):
                for tx in range(bbox[i, 0] // tile_size, (bbox[i, 2] - 1) // tile_size + 1):
                    tile = ty * tiles_x + tx
                    if pass_ == 0:
                        counts[tile + 1] += 1
                    else:
                        ids[cursor[tile]] = i
                        cursor[tile] += 1
    return counts, ids


def tile_grid(width: int, height: int, tile_size: int) -> tuple[int, int]:
    return (width + tile_size - 1) // tile_size, (height + tile_size - 1) // tile_size


def bin_commands(sc, width: int, height: int, tile_size: int, n: int, threads: int = 1,
                 paths=None, clear: bool = False) -> Bins:
    """The Bins of `sc`; its PATH draws on up to `threads` threads (bin_path.bin_paths), or
    taken from `paths` (a path_stream.PathSetup) where it binned exactly sc's PATH edges and
    boxes for this frame. `clear`: the frame starts transparent (a layer opened over
    nothing there is drawn without one: tilerast.mask_bins)."""
    tiles_x, tiles_y = tile_grid(width, height, tile_size)
    if paths is not None and _streamed(paths, sc, width, height, tile_size, n):
        path_fields = paths.bins
    else:
        path_fields = bin_paths(sc, tiles_x, tiles_y, tile_size, n, threads)
    ntiles = tiles_x * tiles_y
    if len(sc.tri_xy):
        tri_off, tri_ids = _bin_triangles(sc.tri_xy, sc.tri_bbox, n, tile_size, width, height,
                                          tiles_x, ntiles)
    else:   # no kernel call, not even its load from the cache (a few ms)
        tri_off, tri_ids = np.zeros(ntiles + 1, np.int64), np.zeros(0, np.int32)
    if len(sc.seg_bbox):
        seg_off, seg_ids = _bin_boxes(sc.seg_bbox, np.ones(len(sc.seg_bbox), np.bool_),
                                      tile_size, tiles_x, ntiles)
    else:
        seg_off, seg_ids = np.zeros(ntiles + 1, np.int64), np.zeros(0, np.int32)
    is_layer = (sc.draw_op == _PUSH) | (sc.draw_op == _POP)
    if not is_layer.any():   # no layer: no mask either
        return Bins(tri_off, tri_ids, seg_off, seg_ids, np.zeros(ntiles + 1, np.int64),
                    np.zeros(0, np.int32), *path_fields)
    layer_off, layer_ids = _bin_boxes(sc.draw_bbox, is_layer, tile_size, tiles_x, ntiles)
    bins = Bins(tri_off, tri_ids, seg_off, seg_ids, layer_off, layer_ids, *path_fields)
    if has_masks(sc.draw_op, sc.draw_rule):
        bins = cull_bins(bins, sc, tile_size, width, clear)
    return bins


def _streamed(paths, sc, width: int, height: int, tile_size: int, n: int) -> bool:
    """Whether `paths` binned sc's PATH draws: the frame it was made for, the very edge
    array setup took from it (clipped strokes' edges merged in make a new one), and the
    same boxes (setup zeroes those of draws whose paint it drops)."""
    if paths.frame[1:] != (width, height, n, tile_size) or paths.edge_fx is not sc.edge_fx:
        return False
    k = len(paths.bbox)
    rows = sc.draw_op[:k] == _PATH
    box = paths.bbox[rows]
    box[(box[:, 0] >= box[:, 2]) | (box[:, 1] >= box[:, 3])] = 0
    return bool((sc.draw_op[k:] != _PATH).all() and np.array_equal(box, sc.draw_bbox[:k][rows]))


# A pixel shaded by an image or gradient paint (once per covered pixel, see blend.py) takes
# about 45 ns; a unit of the estimate is about 4 us (a tile's resolve, or a full triangle
# entry, measured on a_rect and d_image8x): a shaded pixel weighs 1/90 of a unit.
_SHADED_PIXEL = 1.0 / 90.0
_NO_IDS = np.zeros(0, np.int64)   # the tiles of no entries (tile_costs)


def tile_costs(bins: Bins, sc, tile_size: int) -> np.ndarray:
    """A cost estimate per tile for scheduling heaviest first: partial triangles and path
    entries weigh most, and a draw with an image or gradient paint weighs the pixels of the
    tile it shades. A term with no entries is skipped (adding its zeros changes no value):
    a small icon's frame has few kinds of entry, and each numpy call costs microseconds."""
    ntiles = len(bins.tri_off) - 1
    tris = bins.tri_ids
    # differences of the offsets by slices: np.diff's Python wrapper costs more than its work
    seg, lay = bins.seg_off, bins.layer_off
    cost = (seg[1:] - seg[:-1]) * 2.0 + (lay[1:] - lay[:-1]) * 8.0 + 1.0
    tile_of = _NO_IDS
    if len(tris):
        partial = (tris & 1) == 0
        tile_of = np.repeat(np.arange(ntiles), bins.tri_off[1:] - bins.tri_off[:-1])
        cost = np.bincount(tile_of, weights=np.where(partial, 4.0, 1.0),
                           minlength=ntiles).astype(np.float64) + cost
    # a PATH entry walks the tile's rows and blends what it covers, about 4 units, plus its
    # edges' crossings; a whole-tile entry weighs what a full triangle does
    ent = bins.path_ent
    path_tile = _NO_IDS
    if len(ent):
        eoff, poff = bins.ent_eoff, bins.path_off
        edges = (eoff[1:] - eoff[:-1])[ent]
        path_tile = np.repeat(np.arange(ntiles), poff[1:] - poff[:-1])
        cost += np.bincount(path_tile, weights=np.where(edges > 0, 4.0 + 0.4 * edges, 1.0),
                            minlength=ntiles)
    if not (sc.draw_kind != _SOLID).any():
        return cost
    draw = np.concatenate([sc.tri_draw[tris >> 1], bins.ent_draw[ent]]).astype(np.int64)
    tile_of = np.concatenate([tile_of, path_tile])
    shaded = sc.draw_kind[draw] != _SOLID
    if shaded.any():   # each (tile, draw) pair once, however many triangles the draw has
        pairs = np.unique(tile_of[shaded] * len(sc.draw_kind) + draw[shaded])
        cost += np.bincount(pairs // len(sc.draw_kind), minlength=ntiles) \
            * (tile_size * tile_size * _SHADED_PIXEL)
    return cost

