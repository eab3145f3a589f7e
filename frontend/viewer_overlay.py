"""What the viewer draws on top of a frame: the heads-up line, the help, the pixel inspector
and the error panel.

Input: the pygame window surface, a font, and plain values (text lines, a
`tilerast.inspect.PixelSamples`, the cursor position). Output: pixels drawn on that surface;
nothing here renders SVG or keeps state.
"""
from __future__ import annotations

import pygame

HELP = [
    ("drag", "pan"),
    ("wheel", "zoom about the cursor"),
    ("space", "reset the view"),
    ("= / -", "sample rate up / down (1x1 .. 8x8)"),
    ("left / right, page up / down", "previous / next file"),
    ("d", "per-tile debug overlay (grid, draws heat map, time, worker)"),
    ("z", "pixel inspector: the NxN samples under the cursor"),
    ("c", "colour space: linear light / sRGB"),
    ("f", "image filter: nearest / bilinear / trilinear"),
    ("s", "save a PNG of the current view"),
    ("h", "this help"),
    ("q / Escape", "quit"),
]

_PANEL = (24, 24, 28)        # panels are dark and mostly opaque so text reads over any drawing
_PANEL_ALPHA = 225
_TEXT = (235, 235, 235)
_DIM = (150, 150, 160)
_ERROR = (255, 110, 100)
_PAD = 8
_CELL = 44           # inspector cell: room for four 3-digit values in the small font
_SMALL_SIZE = 13     # pygame's default font at 13 px is 9 px tall: 4 lines fit in a cell
HUD_HEIGHT = 22


def fonts() -> tuple[pygame.font.Font, pygame.font.Font]:
    """The normal and the small font (pygame's built-in one, no system fonts needed)."""
    pygame.font.init()
    return pygame.font.Font(None, 20), pygame.font.Font(None, _SMALL_SIZE)


def _panel(surface: pygame.Surface, rect: pygame.Rect) -> None:
    shade = pygame.Surface(rect.size, pygame.SRCALPHA)
    shade.fill((*_PANEL, _PANEL_ALPHA))
    surface.blit(shade, rect.topleft)


def draw_hud(surface: pygame.Surface, font: pygame.font.Font, text: str) -> None:
    """One line along the bottom edge of the window."""
    w, h = surface.get_size()
    _panel(surface, pygame.Rect(0, h - HUD_HEIGHT, w, HUD_HEIGHT))
    surface.blit(font.render(text, True, _TEXT), (_PAD, h - HUD_HEIGHT + 4))


def draw_help(surface: pygame.Surface, font: pygame.font.Font) -> None:
    keys = [font.render(k, True, _TEXT) for k, _ in HELP]
    what = [font.render(v, True, _DIM) for _, v in HELP]
    title = font.render("tilerast viewer", True, _TEXT)
    kw = max(s.get_width() for s in keys)
    line = font.get_linesize() + 2
    w = kw + max(s.get_width() for s in what) + 4 * _PAD
    h = line * (len(HELP) + 1) + 2 * _PAD
    sw, sh = surface.get_size()
    rect = pygame.Rect(max(0, (sw - w) // 2), max(0, (sh - h) // 2), w, h)
    _panel(surface, rect)
    surface.blit(title, (rect.x + _PAD, rect.y + _PAD))
    for i, (k, v) in enumerate(zip(keys, what)):
        y = rect.y + _PAD + line * (i + 1)
        surface.blit(k, (rect.x + _PAD, y))
        surface.blit(v, (rect.x + 3 * _PAD + kw, y))


def draw_error(surface: pygame.Surface, font: pygame.font.Font, lines: list[str]) -> None:
    """The error panel shown instead of a frame that could not be made."""
    sw, sh = surface.get_size()
    texts = [font.render(t, True, _ERROR if i == 0 else _TEXT) for i, t in enumerate(lines)]
    w = min(sw, max(t.get_width() for t in texts) + 2 * _PAD)
    line = font.get_linesize() + 2
    rect = pygame.Rect(max(0, (sw - w) // 2), max(0, sh // 3), w, line * len(texts) + 2 * _PAD)
    _panel(surface, rect)
    for i, t in enumerate(texts):
        surface.blit(t, (rect.x + _PAD, rect.y + _PAD + i * line))


def inspector_rect(surface_size: tuple[int, int], n: int, cursor: tuple[int, int],
                   line: int, text_w: int) -> pygame.Rect:
    """Where the inspector panel goes: beside the cursor, kept inside the window."""
    w = max(n * _CELL, text_w) + 2 * _PAD
    h = n * _CELL + 2 * _PAD + 3 * line
    sw, sh = surface_size
    x = cursor[0] + 24 if cursor[0] + 24 + w <= sw else cursor[0] - 24 - w
    y = min(max(0, cursor[1] - h // 2), max(0, sh - HUD_HEIGHT - h))
    return pygame.Rect(max(0, x), y, w, h)


def draw_inspector(surface: pygame.Surface, font: pygame.font.Font,
                   small: pygame.font.Font, ps, cursor: tuple[int, int]) -> pygame.Rect:
    """The N x N samples of the pixel under the cursor, one magnified cell each with its
    straight RGBA8 value, then the pixel they resolve to. Returns the panel's rectangle."""
    n = ps.sample_rate
    line = font.get_linesize() + 2
    title = font.render(f"pixel ({ps.x}, {ps.y})  {n}x{n} samples, {ps.color_space}", True,
                        _TEXT)
    r, g, b, a = (int(v) for v in ps.pixel)
    resolved = font.render(f"resolved: rgba({r}, {g}, {b}, {a})", True, _TEXT)
    rect = inspector_rect(surface.get_size(), n, cursor, line,
                          max(title.get_width(), resolved.get_width()))
    _panel(surface, rect)
    pygame.draw.rect(surface, _TEXT, pygame.Rect(cursor[0] - 1, cursor[1] - 1, 3, 3), 1)
    gx, gy = rect.x + _PAD, rect.y + _PAD + line
    surface.blit(title, (gx, rect.y + _PAD))
    for sy in range(n):
        for sx in range(n):
            r, g, b, a = (int(v) for v in ps.encoded[sy, sx])
            cell = pygame.Rect(gx + sx * _CELL, gy + sy * _CELL, _CELL - 1, _CELL - 1)
            # a sample is shown over white, as the frame is
            k = a / 255.0
            shown = tuple(int(c * k + 255 * (1 - k) + 0.5) for c in (r, g, b))
            surface.fill(shown, cell)
            ink = (0, 0, 0) if sum(shown) > 384 else (255, 255, 255)
            for i, v in enumerate((r, g, b, a)):
                surface.blit(small.render(f"{'rgba'[i]}{v}", True, ink),
                             (cell.x + 3, cell.y + 2 + i * (_SMALL_SIZE - 3)))
    surface.blit(resolved, (gx, gy + n * _CELL + 4))
    return rect
