"""Numeric limits of the backend, each with the reason for its value.

Inputs: none. Outputs: constants read by setup, bin, the kernels and the frontends.
"""

# Vertices are snapped once to a global fixed-point grid of 1/256 px: 8 subpixel bits, as
# GPUs use. Sample positions (x + (s + 0.5)/N) live on a finer lattice of 1/(256 N) px, so
# they are exact integers for every N; vertices are scaled by N onto that lattice.
SUBPIXEL_BITS = 8
FIXED_ONE = 1 << SUBPIXEL_BITS

MAX_SAMPLE_RATE = 8  # N x N samples per pixel, N in 1..8

# Geometry is clipped to a guard box of +-GUARD_PX pixels before snapping. Overflow bound:
# a lattice coordinate is at most GUARD_PX * FIXED_ONE * MAX_SAMPLE_RATE = 2**17 * 2**8 * 2**3
# = 2**28, so edge coefficients and offsets are below 2**29 and an edge function
# A*dx + B*dy stays below 2**59, well inside int64 (2**63).
GUARD_PX = 1 << 17

# A frame must sit inside the guard box with room to spare (its curves are flattened
# accurately up to a guard band beyond it): a frame with a longer side would draw nothing past
# GUARD_PX and is refused (setup.max_side_check); the frontend renders a larger canvas as
# blocks of at most this side, each its own frame (frontend.blocks).
MAX_CANVAS_SIDE = 1 << 16

# Default refusal limit for canvas area (about 268 M pixels; 1 GiB of RGBA8 output).
DEFAULT_MAX_PIXELS = 1 << 28

# Tile edge in pixels. 64 keeps one tile's planar colour planes (4 x 64 x 64 float32 = 64 KiB)
# in L2 while the per-tile bookkeeping stays small next to the pixel work.
DEFAULT_TILE_SIZE = 64
MIN_TILE_SIZE = 8
MAX_TILE_SIZE = 512

# Nesting depth of group-opacity layers that get a layer of their own; deeper groups have their
# opacity folded into their content (see frontend.flatten).
MAX_LAYER_DEPTH = 32
