"""The SVG reader: an SVG document in, a `frontend.scene.Scene` out.

Input: `load_scene(source, *, base_dir=None)` where source is a path (str or Path) or the
document's bytes (gzip-compressed ones, .svgz, are inflated: frontend.svg.gzip_input);
base_dir is the folder relative <image> files are read from (default: the file's folder;
none for bytes); fonts is a `frontend.text.fontdb.FontOptions` (None: the system's fonts
and resvg's default families); parts > 1: a document of cuts.MIN_CUT_ELEMENTS or more that
may be cut (cuts.may_cut) is returned unresolved, a `deferred.DeferredScene`, which the
flatten may resolve in runs on up to `parts` processes (frontend.resolve_parallel).
Output: a `Scene`. Raises `SvgError` (one-line message) when nothing can be rendered;
partial problems become one-line `Scene.warnings`.

The stages: `parse` (bytes -> element tree), `style` + `units` + `color` + `transform` +
`pathdata` + `image_source` (attribute values), `resolve` (element tree -> Scene).
"""
from __future__ import annotations

import os
from pathlib import Path

from frontend.gc_pause import paused_gc
from frontend.scene import Scene

from .gzip_input import gunzipped
from .parse import SvgError, parse_document
from .cuts import may_cut, worth_cutting
from .deferred import DeferredScene
from .resolve import document_resolver, resolve_document

__all__ = ["load_scene", "SvgError"]


def load_scene(source: str | os.PathLike | bytes, *, base_dir: str | os.PathLike | None = None,
               fonts=None, parts: int = 1) -> Scene:
    if isinstance(source, (bytes, bytearray, memoryview)):
        data = bytes(source)
    else:
        path = Path(source)
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise SvgError("cannot read %s: %s" % (path, exc.strerror or exc)) from None
        if base_dir is None:
            base_dir = path.resolve().parent
    data = gunzipped(data)   # .svgz
    with paused_gc():
        root, warnings = parse_document(data)
        base = None if base_dir is None else os.fspath(base_dir)
        if parts > 1 and may_cut(data) and worth_cutting(root):
            return DeferredScene(root, document_resolver(root, base, warnings, fonts), warnings)
        return resolve_document(root, base, warnings, fonts)
