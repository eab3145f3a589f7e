"""The viewport: which part of the world the screen shows (the assignment's world -> NDC ->
screen chain), with pan and zoom.

Input: a world-space view centre and span (half the visible extent of the screen's shorter
side), and the screen size. Output: `get_matrix()`, the world -> screen `Affine`.

World -> NDC maps the view box [cx - span*ax, cx + span*ax] x [cy - span*ay, cy + span*ay] to
[0, 1]^2 (ax, ay keep the aspect ratio: the shorter screen side sees exactly 2*span);
NDC -> screen scales by the screen size in pixels.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from .affine import Affine


@dataclass(frozen=True)
class Viewport:
    cx: float
    cy: float
    span: float
    width: int
    height: int

    @staticmethod
    def fit(world_w: float, world_h: float, width: int, height: int) -> "Viewport":
        """Show the world rectangle (0, 0, world_w, world_h) centred, aspect ratio kept."""
        world_w = world_w if world_w > 0 else 1.0
        world_h = world_h if world_h > 0 else 1.0
        scale = min(width / world_w, height / world_h)
        span = min(width, height) / (2.0 * scale)
        return Viewport(world_w / 2.0, world_h / 2.0, span, int(width), int(height))

    def _half_extents(self) -> tuple[float, float]:
        short = min(self.width, self.height)
        return self.span * self.width / short, self.span * self.height / short

    def world_to_ndc(self) -> Affine:
        hx, hy = self._half_extents()
        return Affine.scale(1.0 / (2.0 * hx), 1.0 / (2.0 * hy)) @ Affine.translate(
            -(self.cx - hx), -(self.cy - hy))

    def ndc_to_screen(self) -> Affine:
        return Affine.scale(float(self.width), float(self.height))

    def get_matrix(self) -> Affine:
        return self.ndc_to_screen() @ self.world_to_ndc()

    def snap_frame(self) -> tuple[Affine, tuple[int, int]]:
        """What setup snaps this screen's geometry by: the world -> canvas affine and the
        screen's whole-pixel origin in that canvas (tilerast.setup.setup_commands). A
        screen is its own canvas; a block of a larger one (frontend.blocks) is not."""
        return self.get_matrix(), (0, 0)

    @property
    def scale(self) -> float:
        """Screen pixels per world unit."""
        return min(self.width, self.height) / (2.0 * self.span)

    def pan(self, dx_px: float, dy_px: float) -> "Viewport":
        """Move the content by (dx, dy) screen pixels."""
        s = self.scale
        return replace(self, cx=self.cx - dx_px / s, cy=self.cy - dy_px / s)

    def zoom(self, factor: float, about_x: float, about_y: float) -> "Viewport":
        """Zoom by `factor` (> 1 magnifies) keeping the world point under (about_x, about_y)."""
        wx, wy = self.get_matrix().inverse().apply_point(about_x, about_y)
        cx = wx + (self.cx - wx) / factor
        cy = wy + (self.cy - wy) / factor
        return replace(self, cx=cx, cy=cy, span=self.span / factor)

    def resized(self, width: int, height: int) -> "Viewport":
        """Same world scale and centre on a screen of another size."""
        s = self.scale
        return replace(self, width=int(width), height=int(height),
                       span=min(width, height) / (2.0 * s))
