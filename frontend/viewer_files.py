"""Where the viewer's drawings come from: a file, a directory of them, or a file dialog;
and whether there is a display to open a window on at all.

Input: the path given on the command line (or none). Output: the sorted list of .svg files
to page through (`svg_files`), the path picked in a dialog (`ask_path`), `has_display()`.
Every failure is a `ViewerError` with a one-line message.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path


class ViewerError(Exception):
    """The viewer cannot start; the message is one line."""


def has_display() -> bool:
    """A window can be opened: an X11 or Wayland display, a platform with its own windowing,
    or an SDL video driver chosen explicitly (SDL_VIDEODRIVER=dummy in the tests)."""
    if sys.platform in ("win32", "darwin"):
        return True
    return any(os.environ.get(k) for k in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"))


def svg_files(path: str | os.PathLike) -> list[Path]:
    """One file, or every .svg below a directory in sorted order."""
    p = Path(path)
    if p.is_dir():
        files = sorted(f for f in p.rglob("*") if f.suffix.lower() == ".svg" and f.is_file())
        if not files:
            raise ViewerError(f"no .svg files in {p}")
        return files
    if not p.exists():
        raise ViewerError(f"{p}: no such file or directory")
    return [p]


def ask_path() -> str | None:
    """A small Tk window: open one SVG file, or a folder of them. None when cancelled."""
    try:
        import tkinter as tk
        from tkinter import filedialog
    except ImportError:
        raise ViewerError("no PATH given and no file dialog (tkinter is not installed)") from None
    try:
        root = tk.Tk()
    except tk.TclError as e:
        raise ViewerError(f"no PATH given and the file dialog cannot open: {e}") from None
    chosen: list[str] = []

    def pick(ask) -> None:
        got = ask()
        if got:
            chosen.append(got)
            root.quit()

    root.title("tilerast view")
    tk.Label(root, text="Open an SVG file, or a folder of them").pack(padx=16, pady=(12, 6))
    row = tk.Frame(root)
    row.pack(padx=16, pady=(0, 12))
    tk.Button(row, text="File...", command=lambda: pick(lambda: filedialog.askopenfilename(
        parent=root, filetypes=[("SVG", "*.svg"), ("all files", "*")]))).pack(side="left")
    tk.Button(row, text="Folder...", command=lambda: pick(
        lambda: filedialog.askdirectory(parent=root, mustexist=True))).pack(side="left", padx=8)
    tk.Button(row, text="Cancel", command=root.quit).pack(side="left")
    root.protocol("WM_DELETE_WINDOW", root.quit)
    root.mainloop()
    root.destroy()
    return chosen[0] if chosen else None
