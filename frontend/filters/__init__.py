"""Filter effects: the SVG filter primitives and CSS filter functions, as resvg renders
them, on planar premultiplied buffers. `model` is the scene description the SVG reader
fills (frontend/svg/filter_parse.py), `apply` the flattener's entry point, `chain` the
table of primitives over named results, one module per family of primitives beside it."""
