"""Render the reference PNG beside every test scene in this folder tree, with resvg.

Input: every svg/<category>/<feature>/<case>.svg except svg/samples. Output: <case>.png
beside it, rendered by resvg (the resvg_py package) at twice the SVG's size. The references
come from that other renderer, not from tilerast; run this again only to add a scene:

    pip install resvg-py && python svg/make_references.py
"""
from __future__ import annotations

from pathlib import Path

import resvg_py

HERE = Path(__file__).resolve().parent
SCALE = 2


def main() -> None:
    for svg in sorted(HERE.rglob("*.svg")):
        if svg.parent.name == "samples":
            continue
        text = svg.read_text()
        png = resvg_py.svg_to_bytes(svg_string=text, width=100 * SCALE, height=100 * SCALE,
                                    dpi=96.0)
        svg.with_suffix(".png").write_bytes(bytes(png))
        print(svg.relative_to(HERE))


if __name__ == "__main__":
    main()
