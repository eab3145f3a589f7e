"""tilerast, the backend: a CommandList (tilerast.commands) in, pixels out.

setup (fixed point) -> bin (per-tile lists) -> tile kernels (raster, blend, resolve), in-process
or on a TilePool (tilerast.pool); tilerast.render.render_commands is the recipe. Nothing here
knows about SVG.
"""
