"""The interactive viewer: a pygame window onto the tile renderer, `tilerast view [PATH]`.

Input: an .svg file, a directory of them (paged with left/right), or nothing (a file dialog
asks). Output: a resizable window; PNGs of the view on `s`; an exit status from
`run_viewer` (0 closed, 1 could not start, with one line on stderr).

How a frame is made (`Viewer.render_if_needed`):
- one `TilePool` serves the whole session (it compiles or loads the kernels in this process
  before its workers fork, so they start compiled);
- a frame is rendered only when something changed (view, sample rate, colour space, file);
  help, inspector and cursor changes only recompose the last frame;
- while the user drags or zooms, frames are rendered at 1x1; once input has been idle for
  REFINE_DELAY the frame is rendered again at the chosen N x N;
- the scene is flattened once (one CommandList serves 1x1 and N x N frames alike) and again
  only when the view scale has moved more than REFLATTEN_RATIO from the scale it was
  flattened at, and only for a refined frame: flattening can take longer than a frame, so
  interactive frames reuse what there is; a pan always reuses the CommandList with a new
  Viewport.
`Viewer.handle(event)` and `render_if_needed()` are the whole event loop, so tests drive
the viewer with posted events on SDL's dummy driver; `run()` is the real loop around them.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # errors stay one line: no banner
import pygame  # noqa: E402

from tilerast.commands import ImageFilter
from tilerast.debug import tile_overlay
from tilerast.inspect import inspect_pixel
from tilerast.limits import MAX_SAMPLE_RATE
from tilerast.pool import TilePool, WorkerError
from tilerast.render import RenderSettings, render_commands
from tilerast.viewport import Viewport

from .flatten import flatten_scene
from .svg import SvgError, load_scene
from .viewer_files import ViewerError, ask_path, has_display, svg_files
from .viewer_overlay import draw_error, draw_help, draw_hud, draw_inspector, fonts

REFINE_DELAY = 0.15     # s of no input before the 1x1 preview is refined: a pause, not a lag
ZOOM_STEP = 1.25        # per wheel notch: eight notches magnify about 6x
REFLATTEN_RATIO = 2.0   # curves flattened to 0.1 px stay under 0.2 px error up to 2x zoom
# Zoom range, relative to the fitted view: 1e5 magnifies a 1-unit detail to the whole window
# while world coordinates (float64, snapped to 1/256 px) keep every bit they need; 1e-3 shrinks
# the drawing to a speck. Beyond either end a notch does nothing.
ZOOM_RANGE = (1e-3, 1e5)
DEFAULT_SIZE = (1024, 768)
_BACKGROUND = (1.0, 1.0, 1.0, 1.0)  # frames are drawn over white, as a browser page is
_EMPTY = (60, 60, 66)
_FAILURES = (SvgError, ValueError, OSError, MemoryError, WorkerError)


_NEXT_FILTER = {ImageFilter.NEAREST: ImageFilter.BILINEAR,
                ImageFilter.BILINEAR: ImageFilter.TRILINEAR,
                ImageFilter.TRILINEAR: ImageFilter.NEAREST}


def _one_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0] if text else type(e).__name__


class Viewer:
    def __init__(self, files: list[Path], workers: int | None = None,
                 size: tuple[int, int] = DEFAULT_SIZE, sample_rate: int = 4,
                 save_dir: Path | None = None, clock=time.monotonic) -> None:
        self.files = files
        self.workers = RenderSettings(workers=workers).validated().worker_count
        # forked up front: every frame of the session is then worth both workers
        self.pool = TilePool(self.workers).start() if self.workers > 1 else None
        self.sample_rate = sample_rate
        self.color_space = "linear"
        self.image_filter = ImageFilter.TRILINEAR
        self.save_dir = Path.cwd() if save_dir is None else Path(save_dir)
        self.clock = clock
        self.screen = pygame.display.set_mode(size, pygame.RESIZABLE)
        self.font, self.small = fonts()
        self.running = True
        self.show_help = self.show_tiles = self.show_inspector = False
        self.mouse = (size[0] // 2, size[1] // 2)
        self.dragging = False
        self.last_input = -1e9
        self.message = ""
        self.index = 0
        self.open(0)

    # ---- state changes -------------------------------------------------------------------
    def open(self, index: int) -> None:
        """Show file `index`; a file that cannot be read becomes an error panel."""
        self.index = index % len(self.files)
        self.scene, self.error, self.frame = None, None, None
        self._flat: tuple[float, object] | None = None   # (view scale, CommandList)
        self.need_render = self.need_draw = True
        path = self.files[self.index]
        pygame.display.set_caption(f"tilerast - {path.name}")
        try:
            self.scene = load_scene(path)
        except _FAILURES as e:
            self._fail(f"cannot open {path.name}", e)
            return
        self.home()

    def home(self) -> None:
        if self.scene is not None:
            w, h = self.screen.get_size()
            self.viewport = Viewport.fit(self.scene.width, self.scene.height, w, h)
            self.need_render = True

    def _fail(self, what: str, e: BaseException) -> None:
        self.error = [what, _one_line(e)]
        self.frame = None
        self.need_draw = True
        print(f"tilerast: error: {what}: {_one_line(e)}", file=sys.stderr)

    def _interacted(self) -> None:
        self.last_input = self.clock()
        self.need_render = True

    def resize(self, w: int, h: int) -> None:
        w, h = max(1, int(w)), max(1, int(h))
        if self.screen.get_size() == (w, h) and (self.scene is None or (
                self.viewport.width, self.viewport.height) == (w, h)):
            return  # SDL reports the size set_mode just gave us: nothing changed
        if self.screen.get_size() != (w, h):
            self.screen = pygame.display.set_mode((w, h), pygame.RESIZABLE)
        if self.scene is not None:
            self.viewport = self.viewport.resized(w, h)
            self._interacted()
        self.need_draw = True

    def zoom(self, factor: float) -> None:
        """Zoom about the cursor, within ZOOM_RANGE of the fitted view."""
        w, h = self.screen.get_size()
        fitted = Viewport.fit(self.scene.width, self.scene.height, w, h).scale
        lo, hi = ZOOM_RANGE
        if lo <= self.viewport.scale * factor / fitted <= hi:
            self.viewport = self.viewport.zoom(factor, *self.mouse)
            self._interacted()

    def set_sample_rate(self, n: int) -> None:
        n = min(max(n, 1), MAX_SAMPLE_RATE)
        if n != self.sample_rate:
            self.sample_rate = n
            self.need_render = True

    def save(self) -> Path | None:
        from tilerast.png import write_png_atomic
        if self.frame is None:
            self.message = "nothing to save"
            return None
        stem = self.files[self.index].stem
        k = 1
        while (self.save_dir / f"{stem}-view-{k:03d}.png").exists():
            k += 1
        path = self.save_dir / f"{stem}-view-{k:03d}.png"
        try:
            write_png_atomic(self.shown, path, self.workers)
        except OSError as e:
            self.message = f"cannot save: {_one_line(e)}"
            return None
        self.message = f"saved {path}"
        self.need_draw = True
        return path

    # ---- events --------------------------------------------------------------------------
    def handle(self, event: pygame.event.Event) -> None:
        t = event.type
        if t == pygame.QUIT:
            self.running = False
        elif t == pygame.KEYDOWN:
            self._key(event.key)
        elif t == pygame.MOUSEBUTTONDOWN and event.button == 1:
            self.dragging = True
            self.mouse = event.pos
        elif t == pygame.MOUSEBUTTONUP and event.button == 1:
            self.dragging = False
        elif t == pygame.MOUSEMOTION:
            dx, dy = event.pos[0] - self.mouse[0], event.pos[1] - self.mouse[1]
            self.mouse = event.pos
            if self.dragging and self.scene is not None and (dx or dy):
                self.viewport = self.viewport.pan(dx, dy)
                self._interacted()
            elif self.show_inspector:
                self.need_draw = True
        elif t == pygame.MOUSEWHEEL and self.scene is not None and event.y:
            self.zoom(ZOOM_STEP ** event.y)
        elif t == pygame.VIDEORESIZE:
            self.resize(event.w, event.h)
        elif t == pygame.WINDOWRESIZED:
            self.resize(event.x, event.y)
        elif t in (pygame.VIDEOEXPOSE, pygame.WINDOWEXPOSED):
            self.need_draw = True

    def _key(self, key: int) -> None:
        self.need_draw = True
        self.message = ""
        if key in (pygame.K_q, pygame.K_ESCAPE):
            self.running = False
        elif key == pygame.K_h:
            self.show_help = not self.show_help
        elif key == pygame.K_SPACE:
            self.home()
        elif key in (pygame.K_EQUALS, pygame.K_PLUS, pygame.K_KP_PLUS):
            self.set_sample_rate(self.sample_rate + 1)
        elif key in (pygame.K_MINUS, pygame.K_KP_MINUS):
            self.set_sample_rate(self.sample_rate - 1)
        elif key in (pygame.K_RIGHT, pygame.K_PAGEDOWN):
            self.open(self.index + 1)
        elif key in (pygame.K_LEFT, pygame.K_PAGEUP):
            self.open(self.index - 1)
        elif key == pygame.K_d:
            self.show_tiles = not self.show_tiles
        elif key == pygame.K_z:
            self.show_inspector = not self.show_inspector
        elif key == pygame.K_c:
            self.color_space = "srgb" if self.color_space == "linear" else "linear"
            self.need_render = True
        elif key == pygame.K_f:
            self.image_filter = _NEXT_FILTER[self.image_filter]
            self._flat = None  # the filter is part of each image paint: flatten again
            self.need_render = True
        elif key == pygame.K_s:
            self.save()

    # ---- frames --------------------------------------------------------------------------
    def settings(self, n: int) -> RenderSettings:
        return RenderSettings(sample_rate=n, workers=self.workers, color_space=self.color_space,
                              background=_BACKGROUND)

    def commands(self, interactive: bool = False):
        """The CommandList for the next frame (one list serves every sample rate), flattened
        again when the view scale has moved more than REFLATTEN_RATIO away from the scale it
        was flattened at (not while the user is still moving: the refined frame will do it)."""
        scale = self.viewport.scale
        got = self._flat
        if got is None or not interactive and max(scale / got[0],
                                                  got[0] / scale) > REFLATTEN_RATIO:
            t0 = time.perf_counter()
            got = (scale, flatten_scene(self.scene, scale, image_filter=self.image_filter,
                                        workers=self.workers))
            self._flat = got
            self.flatten_ms = (time.perf_counter() - t0) * 1e3
        return got[1]

    def refine_pending(self) -> bool:
        return self.frame is not None and self.frame_n != self.sample_rate

    def render_if_needed(self) -> bool:
        """Render a frame if the view changed (1x1 while input is fresh, else N x N), then
        recompose the window if anything on it changed. True when a frame was rendered."""
        rendered = False
        if self.scene is not None:
            interactive = self.clock() - self.last_input < REFINE_DELAY
            n = 1 if interactive else self.sample_rate
            if self.need_render or (not interactive and self.refine_pending()):
                rendered = self._render(n, interactive)
        if rendered or self.need_draw:
            self.draw()
        return rendered

    def _render(self, n: int, interactive: bool = False) -> bool:
        self.need_render = False
        self.flatten_ms = 0.0
        self.error = None
        try:
            cl = self.commands(interactive)
            settings = self.settings(n)
            t0 = time.perf_counter()
            result = render_commands(cl, self.viewport, settings, pool=self.pool)
            self.frame_ms = (time.perf_counter() - t0) * 1e3
        except _FAILURES as e:
            self._fail(f"cannot render {self.files[self.index].name}", e)
            return False
        self.frame, self.result, self.frame_n = result.image, result, n
        self.frame_cl, self.frame_viewport, self.frame_settings = cl, self.viewport, settings
        self._shown = None
        self.need_draw = True
        return True

    @property
    def shown(self) -> np.ndarray:
        """The frame as the window shows it under the overlays: with the tile overlay on `d`."""
        if self._shown is None or self._shown[0] != self.show_tiles:
            img = tile_overlay(self.frame, self.result) if self.show_tiles else self.frame
            self._shown = (self.show_tiles, np.ascontiguousarray(img))
        return self._shown[1]

    def hud_text(self) -> str:
        path = self.files[self.index]
        where = f"{path.name} [{self.index + 1}/{len(self.files)}]"
        if self.frame is None:
            return f"{where}  {self.message or 'no frame'}  h: help"
        n, r = self.frame_n, self.result
        rate = f"{n}x{n}" + (f" (refining to {self.sample_rate}x{self.sample_rate})"
                             if n != self.sample_rate else "")
        flat = f"  flatten {self.flatten_ms:.0f} ms" if self.flatten_ms else ""
        count = len(self.scene.warnings)
        warn = f"  {count} warning{'s' if count > 1 else ''}" if count else ""
        tail = f"  {self.message}" if self.message else ""
        return (f"{where}  scale {self.frame_viewport.scale:.3g}  {rate}  {self.color_space}  "
                f"{self.image_filter.name.lower()}  "
                f"workers {r.workers_used}/{self.workers}  frame {self.frame_ms:.1f} ms"
                f"{flat}{warn}  h: help{tail}")

    def inspected(self):
        x, y = self.mouse
        vp = self.frame_viewport
        if not (0 <= x < vp.width and 0 <= y < vp.height):
            return None
        return inspect_pixel(self.frame_cl, vp, self.frame_settings, x, y)

    def draw(self) -> None:
        self.need_draw = False
        s = self.screen
        s.fill(_EMPTY)
        if self.frame is not None:
            img = self.shown
            # frames are opaque (drawn over white): RGBX copies, RGBA would alpha-blend (25x slower)
            s.blit(pygame.image.frombuffer(img, (img.shape[1], img.shape[0]), "RGBX"), (0, 0))
            if self.show_inspector:
                ps = self.inspected()
                if ps is not None:
                    draw_inspector(s, self.font, self.small, ps, self.mouse)
        elif self.error:
            draw_error(s, self.font, self.error + ["left / right: another file, q: quit"])
        if self.show_help:
            draw_help(s, self.font)
        draw_hud(s, self.font, self.hud_text())
        pygame.display.flip()

    # ---- the loop ------------------------------------------------------------------------
    def pump(self) -> bool:
        """Handle every queued event, then render and draw what changed."""
        for event in pygame.event.get():
            self.handle(event)
        return self.render_if_needed()

    def run(self) -> None:
        while self.running:
            wait_ms = 0
            if self.refine_pending() and not self.need_render:
                left = REFINE_DELAY - (self.clock() - self.last_input)
                wait_ms = max(1, int(left * 1e3) + 1)
            event = pygame.event.wait(wait_ms) if wait_ms else pygame.event.wait()
            if event.type != pygame.NOEVENT:
                self.handle(event)
            self.pump()

    def close(self) -> None:
        if self.pool is not None:
            self.pool.close()


def run_viewer(path: str | None, workers: int | None = None) -> int:
    """`tilerast view [PATH] [--workers K]`: 0 when the window was closed, 1 when it could
    not open (one line on stderr)."""
    try:
        if not has_display():
            raise ViewerError("no display to open the viewer on (DISPLAY is not set)")
        if path is None:
            path = ask_path()
            if path is None:
                return 0
        files = svg_files(path)
        try:
            pygame.display.init()
        except pygame.error as e:
            raise ViewerError(f"cannot open a window: {e}") from None
    except ViewerError as e:
        print(f"tilerast: error: {e}", file=sys.stderr)
        return 1
    viewer = None
    try:
        viewer = Viewer(files, workers)
        viewer.run()
    except pygame.error as e:
        print(f"tilerast: error: the window failed: {_one_line(e)}", file=sys.stderr)
        return 1
    finally:
        if viewer is not None:
            viewer.close()
        pygame.quit()
    return 0
