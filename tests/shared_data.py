"""Where the data beside the project lives (../shared), and a skip when it is absent.

Tests read it in place; nothing from it is copied into the project."""
from __future__ import annotations

from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
SEED_SVG = SHARED / "seed-svg"
CONFORMANCE = SHARED / "conformance" / "resvg"
CONFORMANCE2 = SHARED / "conformance" / "resvg2"
BENCH_SCENES = SHARED / "bench-scenes"
FONTS = SHARED / "fonts"
# The fonts and generic families resvg's references were made with (fonts/README-fonts.md),
# and no system fonts: the keywords of frontend.api.render_svg
REFERENCE_FONTS = dict(font_dirs=(str(FONTS),), system_fonts=False, serif_family="Noto Serif",
                       sans_serif_family="Noto Sans", cursive_family="Yellowtail",
                       fantasy_family="Sedgwick Ave Display", monospace_family="Noto Mono")


def require(path: Path) -> Path:
    if not path.exists():
        pytest.skip(f"{path} is absent (the shared data set lives beside the project, in ../shared)")
    return path


def seed_files() -> list[Path]:
    return sorted(SEED_SVG.rglob("*.svg")) if SEED_SVG.exists() else []
