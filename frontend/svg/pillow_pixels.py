"""A decoded Pillow image's pixels as a numpy array without copying them.

Input: `one_block()`, a context manager to decode (and convert) images under, and then
`pixels_view(im)` for an "RGB", "RGBX" or "RGBA" image decoded under it. Output: an (h, w, 4)
uint8 read-only view of Pillow's own pixel storage (four bytes a pixel for all three modes; an
RGB image's fourth byte is padding), which keeps the image's memory alive; or None where this
Pillow cannot export one (before Pillow's Arrow support, 11.2), and the caller copies.

Why: `Image.tobytes` copies the pixels twice (64 KB pieces, then one join); for a 4096^2 image
that is 0.07 s of a 0.7 s render, and 64 MB of fresh pages. Pillow exports its storage through
the Arrow C data interface (`__arrow_c_array__`, a struct in a PyCapsule), which is read here
with ctypes, as pyarrow would. Arrow needs the rows in one piece of memory, and Pillow's
default allocator splits an image into 16 MB blocks, so `one_block` switches it to one block
per image while the decode runs (a process-wide setting, restored on exit).
"""
from __future__ import annotations

import contextlib
import ctypes

import numpy as np
from PIL import Image


class _ArrowSchema(ctypes.Structure):
    pass


_ArrowSchema._fields_ = [
    ("format", ctypes.c_char_p), ("name", ctypes.c_char_p), ("metadata", ctypes.c_char_p),
    ("flags", ctypes.c_int64), ("n_children", ctypes.c_int64),
    ("children", ctypes.POINTER(ctypes.POINTER(_ArrowSchema))),
    ("dictionary", ctypes.c_void_p), ("release", ctypes.c_void_p),
    ("private_data", ctypes.c_void_p)]


class _ArrowArray(ctypes.Structure):
    pass


_ArrowArray._fields_ = [
    ("length", ctypes.c_int64), ("null_count", ctypes.c_int64), ("offset", ctypes.c_int64),
    ("n_buffers", ctypes.c_int64), ("n_children", ctypes.c_int64),
    ("buffers", ctypes.POINTER(ctypes.c_void_p)),
    ("children", ctypes.POINTER(ctypes.POINTER(_ArrowArray))),
    ("dictionary", ctypes.c_void_p), ("release", ctypes.c_void_p),
    ("private_data", ctypes.c_void_p)]

_capsule_pointer = ctypes.pythonapi.PyCapsule_GetPointer
_capsule_pointer.restype = ctypes.c_void_p
_capsule_pointer.argtypes = [ctypes.py_object, ctypes.c_char_p]

_SUPPORTED = (hasattr(Image.core, "set_use_block_allocator")
              and hasattr(Image.Image, "__arrow_c_array__"))


@contextlib.contextmanager
def one_block():
    """Pillow allocates each image in one piece of memory inside the block."""
    if not _SUPPORTED:
        yield
        return
    before = Image.core.get_use_block_allocator()
    Image.core.set_use_block_allocator(1)
    try:
        yield
    finally:
        Image.core.set_use_block_allocator(before)


def pixels_view(im) -> np.ndarray | None:
    if not _SUPPORTED or im.mode not in ("RGB", "RGBX", "RGBA"):
        return None
    w, h = im.size
    try:
        schema_capsule, array_capsule = im.__arrow_c_array__()
    except ValueError:   # rows in several blocks: not decoded under one_block()
        return None
    schema = _ArrowSchema.from_address(_capsule_pointer(schema_capsule, b"arrow_schema"))
    array = _ArrowArray.from_address(_capsule_pointer(array_capsule, b"arrow_array"))
    # a fixed-size list of four uint8 per pixel: one child array, its buffer 1 the bytes
    if (schema.format != b"+w:4" or schema.n_children != 1 or array.n_children != 1
            or schema.children[0].contents.format != b"C"):
        return None
    child = array.children[0].contents
    if child.length != w * h * 4 or child.offset != 0 or child.n_buffers != 2:
        return None
    raw = (ctypes.c_uint8 * child.length).from_address(child.buffers[1])
    raw.owner = array_capsule   # the capsule releases Pillow's export when it goes
    px = np.frombuffer(raw, np.uint8).reshape(h, w, 4)
    px.flags.writeable = False
    return px
