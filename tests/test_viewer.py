"""The viewer driven by posted events on SDL's dummy video driver: every key does what the
help says, drags and wheel steps move the content by the right amount, overlays come and go,
a broken file shows an error in the window and the session goes on.

The drawings are as big as the window, so the view starts at scale 1 and world coordinates
are screen pixels: expected positions are exact."""
from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # before pygame opens a display

import numpy as np
import pygame
import pytest
from PIL import Image

from frontend import viewer as viewer_mod
from frontend.cli import main as cli_main
from frontend.viewer import REFINE_DELAY, ZOOM_RANGE, ZOOM_STEP, Viewer, run_viewer
from frontend.viewer_overlay import HELP, HUD_HEIGHT
from tilerast import render as render_mod

W, H = 320, 240
RED, BLUE, GREEN, WHITE = (255, 0, 0), (0, 0, 255), (0, 128, 0), (255, 255, 255)
# the red square's left edge at x = 100.3 cuts pixel column 100: at N = 1 its centre (100.5)
# is inside; at N = 2 one sample column of two is (100.75); at N = 4 three of four
A_SVG = f"""<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}">
<rect x="100.3" y="40" width="100" height="100" fill="red"/>
<rect x="20" y="160" width="40" height="40" fill="blue"/></svg>"""
B_SVG = f"""<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}">
<circle cx="160" cy="110" r="60" fill="green"/></svg>"""
BROKEN_SVG = "<svg xmlns='http://www.w3.org/2000/svg'><rect width='10' height='10'"


class Clock:
    """A clock the test moves by hand, so 'input stopped' is exact."""

    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t

    def idle(self) -> None:
        self.t += REFINE_DELAY + 0.01


@pytest.fixture(scope="module", autouse=True)
def display():
    pygame.display.init()
    yield
    pygame.quit()


@pytest.fixture
def folder(tmp_path):
    d = tmp_path / "drawings"
    d.mkdir()
    (d / "a.svg").write_text(A_SVG)
    (d / "b.svg").write_text(B_SVG)
    (d / "c_broken.svg").write_text(BROKEN_SVG)
    return d


@pytest.fixture
def make(folder, tmp_path):
    made = []

    def _make(files=None, **kw):
        pygame.display.init()  # again: run_viewer's pygame.quit() ends the display
        kw.setdefault("workers", 1)
        kw.setdefault("size", (W, H))
        files = files or sorted(folder.glob("*.svg"))
        clock = Clock()
        v = Viewer(files, save_dir=tmp_path, clock=clock, **kw)
        v.clock_ = clock
        v.pump()
        made.append(v)
        return v

    yield _make
    for v in made:
        v.close()


def post(type_, **attrs) -> None:
    pygame.event.post(pygame.event.Event(type_, **attrs))


def key(v: Viewer, k: int) -> None:
    post(pygame.KEYDOWN, key=k, mod=0, unicode="", scancode=0)
    v.pump()


def move(v: Viewer, x: int, y: int, held: bool = False) -> None:
    post(pygame.MOUSEMOTION, pos=(x, y), rel=(0, 0), buttons=(int(held), 0, 0))
    v.pump()


def screen(v: Viewer) -> np.ndarray:
    """The window's pixels above the heads-up line, (H, W, 3)."""
    a = pygame.surfarray.array3d(v.screen).transpose(1, 0, 2)
    return a[:a.shape[0] - HUD_HEIGHT]


def columns(row: np.ndarray, color) -> np.ndarray:
    return np.flatnonzero((row == color).all(axis=-1))


def test_first_frame_is_refined_with_a_heads_up_line(make):
    v = make()
    assert v.frame_n == 4 and v.frame.shape == (H, W, 4)
    s = screen(v)
    assert (s[50:130, 110:190] == RED).all() and (s[5:30, 5:300] == WHITE).all()
    hud = v.hud_text()
    for part in ("a.svg [1/3]", "scale 1", "4x4", "linear", "workers 1/1", "frame"):
        assert part in hud
    assert not v.pump()  # nothing changed: no frame is rendered


def test_drag_moves_the_content_by_the_dragged_amount(make):
    v = make()
    before = v.frame.copy()
    post(pygame.MOUSEBUTTONDOWN, pos=(50, 50), button=1)
    move(v, 70, 60, held=True)
    move(v, 90, 75, held=True)
    assert v.frame_n == 1  # interactive frames are 1x1
    post(pygame.MOUSEBUTTONUP, pos=(90, 75), button=1)
    v.clock_.idle()
    assert v.pump() and v.frame_n == 4  # refined once input stopped
    after = v.frame
    assert np.array_equal(after[25:, 40:], before[:H - 25, :W - 40])
    move(v, 10, 10)  # a move without the button pressed does not pan
    assert np.array_equal(v.frame, after)


def test_wheel_zooms_about_the_cursor(make):
    v = make(sample_rate=1)
    move(v, 20, 160)                 # the blue square's top-left corner
    post(pygame.MOUSEWHEEL, x=0, y=1, flipped=False)
    v.pump()
    s = screen(v)
    side = 40 * ZOOM_STEP            # 50 px: pixel centres 20.5 .. 69.5 are inside
    assert list(columns(s[180], BLUE)) == list(range(20, 20 + int(side)))
    assert list(np.flatnonzero((s[:, 30] == BLUE).all(-1))) == list(range(160, 160 + int(side)))
    assert abs(v.viewport.scale - ZOOM_STEP) < 1e-12
    post(pygame.MOUSEWHEEL, x=0, y=-1, flipped=False)
    v.pump()
    assert list(columns(screen(v)[180], BLUE)) == list(range(20, 60))


def test_space_resets_the_view(make):
    v = make()
    first = v.frame.copy()
    post(pygame.MOUSEBUTTONDOWN, pos=(5, 5), button=1)
    move(v, 60, 33, held=True)
    post(pygame.MOUSEWHEEL, x=0, y=2, flipped=False)
    v.pump()
    post(pygame.MOUSEBUTTONUP, pos=(60, 33), button=1)
    key(v, pygame.K_SPACE)
    v.clock_.idle()
    v.pump()
    assert np.array_equal(v.frame, first)


def test_sample_rate_keys_step_from_1_to_8(make):
    v = make(sample_rate=1)
    g = {}
    assert tuple(screen(v)[60, 100]) == RED  # one sample per pixel: the centre is inside
    for n in (2, 3, 4):
        key(v, pygame.K_EQUALS)
        assert v.frame_n == n and f"{n}x{n}" in v.hud_text()
        g[n] = int(screen(v)[60, 100][1])
    assert 0 < g[4] < g[2] < 255        # 3/4 covered is redder than 1/2 covered
    for _ in range(6):
        key(v, pygame.K_EQUALS)
    assert v.sample_rate == v.frame_n == 8
    for _ in range(9):
        key(v, pygame.K_MINUS)
    assert v.sample_rate == v.frame_n == 1
    assert tuple(screen(v)[60, 100]) == RED


def test_colour_space_key(make):
    v = make(sample_rate=2)
    # pixel column 100 is half red over white: G is 0.5 in the blend space
    assert abs(int(screen(v)[60, 100][1]) - 188) <= 1  # linear light 0.5 encodes to 188
    key(v, pygame.K_c)
    assert "srgb" in v.hud_text()
    assert int(screen(v)[60, 100][1]) == 128             # sRGB 0.5 is code 128
    key(v, pygame.K_c)
    assert "linear" in v.hud_text() and abs(int(screen(v)[60, 100][1]) - 188) <= 1


def test_next_previous_and_a_broken_file(make, capsys):
    v = make()
    a = screen(v).copy()
    key(v, pygame.K_RIGHT)
    assert "b.svg [2/3]" in v.hud_text() and tuple(screen(v)[110, 160]) == GREEN
    key(v, pygame.K_PAGEDOWN)
    assert v.running and v.frame is None and v.error[0] == "cannot open c_broken.svg"
    s = screen(v)
    assert not (s == RED).all(-1).any() and not (s == GREEN).all(-1).any()
    assert (s != (60, 60, 66)).any(-1)[H // 3:H // 3 + 20].any()  # the error panel's text
    assert "error" in capsys.readouterr().err
    key(v, pygame.K_RIGHT)                   # wraps around to the first file
    assert np.array_equal(screen(v), a)
    key(v, pygame.K_LEFT)
    assert v.error is not None
    key(v, pygame.K_PAGEUP)
    assert "b.svg" in v.hud_text() and v.error is None


def test_debug_overlay_appears_and_disappears(make):
    v = make()
    plain = screen(v).copy()
    key(v, pygame.K_d)
    s = screen(v)
    assert (s[5:200, 64] == (40, 40, 40)).all()     # the tile grid (64 px tiles)
    assert (s[64, 5:300] == (40, 40, 40)).all()
    assert (s[5:60, 5:60] == WHITE).all()                # tile (0, 0) draws nothing
    assert not (s[30:60, 70:99] == WHITE).all(-1).any()  # tile (1, 0) draws: tinted
    assert (s[1:30, 66:110].max(-1) < 80).any()          # and labelled (worker, draws, time)
    key(v, pygame.K_d)
    assert np.array_equal(screen(v), plain)


def test_help_overlay_appears_and_disappears(make):
    v = make()
    plain = screen(v).copy()
    key(v, pygame.K_h)
    s = screen(v)
    changed = (s != plain).any(-1)
    assert changed[H // 2 - 20:H // 2 + 20, W // 2 - 50:W // 2 + 50].mean() > 0.5
    assert {k for k, _ in HELP} >= {"h", "d", "z", "c", "s", "space", "q / Escape"}
    key(v, pygame.K_h)
    assert np.array_equal(screen(v), plain)


def test_pixel_inspector_shows_the_samples_under_the_cursor(make):
    v = make(sample_rate=2, size=(2 * W, H))   # room beside the cursor; the drawing at +160
    plain = screen(v).copy()
    key(v, pygame.K_z)
    move(v, 260, 60)                           # pixel column 100 of the drawing
    ps = v.inspected()
    assert ps.samples.shape == (2, 2, 4)
    assert (ps.encoded[:, 0, :3] == WHITE).all() and (ps.encoded[:, 1, :3] == RED).all()
    assert np.array_equal(ps.pixel, v.frame[60, 260])
    s = screen(v)
    panel = (s != plain).any(-1)
    assert panel[:, 284:].any() and not panel[:, :258].any()  # drawn beside the cursor
    assert (s[:, 284:] == RED).all(-1).sum() > 30 * 30        # the magnified red samples
    key(v, pygame.K_z)
    assert np.array_equal(screen(v), plain)


def test_save_key_writes_the_view(make, tmp_path):
    v = make()
    key(v, pygame.K_d)
    key(v, pygame.K_s)
    saved = tmp_path / "a-view-001.png"
    png = np.asarray(Image.open(saved))
    assert np.array_equal(png, v.shown)
    assert np.array_equal(png[:H - HUD_HEIGHT, :, :3], screen(v))
    key(v, pygame.K_s)
    assert (tmp_path / "a-view-002.png").exists() and "saved" in v.hud_text()


def test_quit_keys(make):
    for k in (pygame.K_q, pygame.K_ESCAPE):
        v = make()
        key(v, k)
        assert not v.running
    v = make()
    post(pygame.QUIT)
    v.pump()
    assert not v.running


def test_resize_keeps_scale_and_centre(make):
    v = make(sample_rate=1)
    post(pygame.VIDEORESIZE, w=400, h=300, size=(400, 300))
    v.clock_.idle()
    v.pump()
    assert v.screen.get_size() == (400, 300) and v.frame.shape == (300, 400, 4)
    s = screen(v)        # the centre stays: content moves by half the growth, (40, 30)
    assert list(columns(s[200], BLUE)) == list(range(60, 100))


def test_pan_reuses_the_commands_and_a_big_zoom_flattens_again(make):
    v = make()
    cl = v.frame_cl
    post(pygame.MOUSEBUTTONDOWN, pos=(5, 5), button=1)
    move(v, 50, 50, held=True)
    post(pygame.MOUSEBUTTONUP, pos=(50, 50), button=1)
    v.clock_.idle()
    v.pump()
    assert v.frame_cl is cl and v.flatten_ms == 0.0
    post(pygame.MOUSEBUTTONDOWN, pos=(50, 50), button=1)
    move(v, 60, 50, held=True)
    preview = v.frame_cl                               # the 1x1 list, now flattened
    post(pygame.MOUSEBUTTONUP, pos=(60, 50), button=1)
    post(pygame.MOUSEWHEEL, x=0, y=4, flipped=False)   # 1.25^4 = 2.4x: past the 2x bound
    v.pump()
    assert v.frame_n == 1 and v.frame_cl is preview and v.flatten_ms == 0.0  # no hitch
    v.clock_.idle()
    v.pump()
    assert v.frame_n == 4 and v.frame_cl is not cl and v.flatten_ms > 0
    assert v.frame_cl is v.commands()                # and the new list is kept


def test_one_persistent_pool_with_the_same_pixels(make, monkeypatch):
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)  # even tiny frames use the pool
    single = make().frame.copy()
    v = make(workers=2)
    pids = v.pool.pids()
    assert len(pids) == 2 and np.array_equal(v.frame, single)
    assert "workers 2/2" in v.hud_text()
    for dx in (10, -10):
        post(pygame.MOUSEBUTTONDOWN, pos=(100, 100), button=1)
        move(v, 100 + dx, 100, held=True)
        post(pygame.MOUSEBUTTONUP, pos=(100 + dx, 100), button=1)
        v.clock_.idle()
        v.pump()
    assert v.pool.pids() == pids and np.array_equal(v.frame, single)


def test_without_a_display_one_line_and_exit_1(folder, monkeypatch, capsys):
    for k in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(k, raising=False)
    monkeypatch.setattr(viewer_mod.sys, "platform", "linux")
    assert run_viewer(str(folder / "a.svg")) == 1
    assert cli_main(["view", str(folder)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("no display" in e for e in err)


def test_bad_path_one_line_and_exit_1(tmp_path, capsys):
    assert run_viewer(str(tmp_path / "missing.svg")) == 1
    (tmp_path / "empty").mkdir()
    assert run_viewer(str(tmp_path / "empty")) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "no such file" in err[0] and "no .svg files" in err[1]


def test_zoom_stops_at_the_ends_of_its_range(make):
    v = make(sample_rate=1)
    for notches, (lo, hi) in ((1, (ZOOM_RANGE[1] / ZOOM_STEP, ZOOM_RANGE[1])),
                              (-1, (ZOOM_RANGE[0], ZOOM_RANGE[0] * ZOOM_STEP))):
        for _ in range(200):
            post(pygame.MOUSEWHEEL, x=0, y=notches, flipped=False)
        assert v.pump()
        assert lo <= v.viewport.scale <= hi   # the fitted scale is 1
        assert v.frame is not None and v.error is None


def test_the_real_loop_runs_posted_events_until_quit(make):
    v = make()
    for k in (pygame.K_EQUALS, pygame.K_c):
        post(pygame.KEYDOWN, key=k, mod=0, unicode="", scancode=0)
    post(pygame.QUIT)
    v.run()
    assert not v.running and v.frame_n == 5 and "5x5  srgb" in v.hud_text()


def test_no_path_asks_and_a_cancelled_dialog_exits_0(folder, monkeypatch, capsys):
    monkeypatch.setattr(viewer_mod, "ask_path", lambda: None)
    assert run_viewer(None) == 0
    asked = []

    def ask():
        asked.append(True)
        pygame.event.post(pygame.event.Event(pygame.QUIT))  # close the window at once
        return str(folder)

    monkeypatch.setattr(viewer_mod, "ask_path", ask)
    assert run_viewer(None, workers=1) == 0 and asked
    assert "error: cannot open c_broken.svg" not in capsys.readouterr().err  # a.svg opened


def test_a_dialog_that_cannot_open_is_one_line_and_exit_1(monkeypatch, capsys):
    import tkinter

    def no_tk(*a, **k):
        raise tkinter.TclError("no display name and no $DISPLAY environment variable")

    monkeypatch.setattr(tkinter, "Tk", no_tk)
    assert run_viewer(None) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "file dialog cannot open" in err[0]


def test_filter_key_cycles_the_image_filter(make, tmp_path):
    import base64
    import io
    checker = (np.indices((4, 4)).sum(axis=0) % 2 * 255).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(checker, "L").convert("RGBA").save(buf, format="PNG")
    uri = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
    svg = tmp_path / "image.svg"
    svg.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" '
                   f'xmlns:xlink="http://www.w3.org/1999/xlink" width="{W}" height="{H}">'
                   f'<image x="0" y="0" width="160" height="160" xlink:href="{uri}"/></svg>')
    v = make(files=[svg], sample_rate=1)
    assert "trilinear" in v.hud_text()
    key(v, pygame.K_f)
    assert "nearest" in v.hud_text()
    nearest = screen(v)[:160, :160].copy()
    assert set(np.unique(nearest)) <= {0, 255}          # texel blocks, nothing in between
    key(v, pygame.K_f)
    assert "bilinear" in v.hud_text()
    blended = screen(v)[:160, :160]
    assert ((blended > 0) & (blended < 255)).any()     # neighbouring texels mixed
    key(v, pygame.K_f)
    assert "trilinear" in v.hud_text()


def test_the_heads_up_line_counts_warnings_in_words(folder, make):
    one = folder / "d_one.svg"
    one.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}">'
                   '<path d="M0 0 L10 10 Q"/></svg>')
    two = folder / "e_two.svg"
    two.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}">'
                   '<path d="M0 0 L10 10 Q"/><path d="M5 5 L9 9 C"/></svg>')
    assert "  1 warning  " in make([one]).hud_text()
    assert "  2 warnings  " in make([two]).hud_text()
    assert "warning" not in make([folder / "a.svg"]).hud_text()
