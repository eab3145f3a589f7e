"""Where an <image> gets its pixels: data: URIs and files beside the SVG.

Input: the href string and the folder of the SVG file (None when the SVG came as bytes).
Output: `load_image(href, base_dir)` -> (pixels, None) with pixels an (h, w, 4) uint8 straight
RGBA array (read-only: every frame that draws it shares it), or (None, warning) with a
one-line reason. Never raises.

Safety rules: only `data:` URIs (base64 or percent-encoded) and relative paths that stay
inside `base_dir` (no absolute paths, no `..` escapes, no symlink escapes, no URL schemes
such as http: or file:). An image whose header promises more than `MAX_PIXELS` pixels is
refused before its pixels are decoded; truncated or corrupt data is a warning.

Decoders: 8-bit RGB and RGBA PNGs (most embedded images) by frontend.svg.png_decode, which
is faster than Pillow and gives Pillow's pixels; every other file, and a PNG that module
leaves (other formats, broken data), by Pillow, imported only then.
"""
from __future__ import annotations

import base64
import binascii
import io
import os
import re
from urllib.parse import unquote, unquote_to_bytes

import numpy as np

from . import png_decode
from .b64decode import decode_plain

MAX_PIXELS = 2 ** 26          # 64 Mpx: 256 MiB of RGBA, far above any sane SVG image
MAX_FILE_BYTES = 256 << 20    # a compressed image larger than this is refused unread

_DATA = re.compile(r"\s*data:([^,]*?),", re.S | re.I)   # the payload is what follows
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")
_WHITESPACE = b" \t\n\r\f\v"


def _rgba(im, w: int, h: int) -> np.ndarray:
    """The decoded image as (h, w, 4) uint8 RGBA, read-only, with as few full-size copies as
    Pillow allows (each fresh 64 MB buffer of a 4096^2 image costs 0.1-0.3 s in page faults):
    Pillow's own storage where it can export it (pillow_pixels), else one copy. Pillow keeps
    an RGB pixel in four bytes, the fourth 255, so an RGB image's storage is its RGBA; the
    fourth byte is checked rather than assumed."""
    from .pillow_pixels import one_block, pixels_view
    if im.mode == "RGB":
        px = pixels_view(im)
        if px is None:
            px = np.frombuffer(im.tobytes("raw", "RGBX"), np.uint8).reshape(h, w, 4)
        if px[..., 3].min() == 255:
            return px
    if im.mode != "RGBA":
        with one_block():
            im = im.convert("RGBA")
    px = pixels_view(im)
    return px if px is not None else np.frombuffer(im.tobytes(), np.uint8).reshape(h, w, 4)


def decode_image(raw) -> tuple[np.ndarray | None, str | None]:
    """An image file's bytes (any buffer) -> (pixels, None) or (None, warning)."""
    png = png_decode.read_header(raw)
    if png is not None:   # the common PNG, decoded here (frontend.svg.png_decode)
        if png.width * png.height > MAX_PIXELS:
            return None, "image: %dx%d is over the %d-pixel limit" % (
                png.width, png.height, MAX_PIXELS)
        pixels = png_decode.decode_pixels(raw, png)
        if pixels is not None:
            return pixels, None
    return _pillow_decode(raw)


def _pillow_decode(raw) -> tuple[np.ndarray | None, str | None]:
    """Every other image, and a PNG frontend.svg.png_decode leaves to Pillow."""
    from PIL import Image, UnidentifiedImageError   # 20-40 ms: only for such images
    from .pillow_pixels import one_block
    try:
        with Image.open(io.BytesIO(raw)) as im:
            w, h = im.size
            if w * h > MAX_PIXELS:
                return None, "image: %dx%d is over the %d-pixel limit" % (w, h, MAX_PIXELS)
            if w == 0 or h == 0:
                return None, "image: empty image"
            with one_block():
                im.load()
            return _rgba(im, w, h), None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError, EOFError,
            Image.DecompressionBombError) as exc:
        if isinstance(exc, UnidentifiedImageError):   # its text names a Python object
            return None, "image: cannot decode (not a known image format)"
        return None, "image: cannot decode (%s)" % str(exc).splitlines()[0][:80] \
            if str(exc) else "image: cannot decode"


def _data_uri(href: str, meta: str, start: int) -> tuple[np.ndarray | None, str | None]:
    """The image of a data: URI whose payload is href[start:] (not sliced out: a 4096^2
    image's payload is 21 MB, each copy of it a few ms)."""
    meta_l = meta.lower()
    if "svg" in meta_l:
        return None, "image: SVG images are not supported"
    if meta_l.rstrip().endswith(";base64"):
        # percent-escapes inside base64 are rare, so unquote only when there is one
        if href.find("%", start) >= 0:
            text, start = unquote(href[start:]).encode("latin-1", "replace"), 0
        else:   # latin-1 keeps one byte per character, so the payload stays at `start`
            text = href.encode("latin-1", "replace")
        raw = decode_plain(memoryview(text)[start:])
        if raw is None:   # not plain base64: decoded leniently, as browsers do
            text = text[start:].translate(None, _WHITESPACE)
            text += b"=" * (-len(text) % 4)   # tolerate missing padding
            try:
                raw = base64.b64decode(text, validate=False)
            except (binascii.Error, ValueError):
                return None, "image: invalid base64 data"
    else:
        raw = unquote_to_bytes(href[start:])
    return decode_image(raw)


def _file(href: str, base_dir: str | None) -> tuple[np.ndarray | None, str | None]:
    if base_dir is None:
        return None, "image: '%s' is a file reference but the SVG has no folder" % href[:60]
    rel = unquote(href.split("#", 1)[0].split("?", 1)[0])
    parts = rel.replace("\\", "/").split("/")
    if rel.startswith(("/", "\\")) or os.path.isabs(rel) or ".." in parts:
        return None, "image: '%s' points outside the SVG's folder" % href[:60]
    root = os.path.realpath(base_dir)
    path = os.path.realpath(os.path.join(root, *[p for p in parts if p]))
    if os.path.commonpath([root, path]) != root:
        return None, "image: '%s' points outside the SVG's folder" % href[:60]
    try:
        if os.path.getsize(path) > MAX_FILE_BYTES:
            return None, "image: '%s' is too large" % href[:60]
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError:
        return None, "image: cannot read '%s'" % href[:60]
    return decode_image(raw)


def load_image(href: str | None, base_dir: str | None) -> tuple[np.ndarray | None, str | None]:
    if not href or not href.strip():
        return None, "image: no href"
    m = _DATA.match(href)
    if m:
        return _data_uri(href, m.group(1), m.end())
    if _SCHEME.match(href.strip()):
        return None, "image: only data: URIs and relative files are loaded, not '%s'" \
            % href.strip()[:40]
    return _file(href.strip(), base_dir)
