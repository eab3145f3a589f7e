"""The `render` command's font options, shared by single renders and directory mode.

Input: an argparse parser (`add_font_arguments`) and later its parsed namespace
(`fonts_of`). Output: the --font-* options on the parser, and a
`frontend.text.fontdb.FontOptions` built from them.
"""
from __future__ import annotations

GENERIC_FAMILIES = ("serif", "sans-serif", "cursive", "fantasy", "monospace")


def add_font_arguments(r) -> None:
    r.add_argument("--font-dir", action="append", default=[], metavar="DIR",
                   help="also load the fonts in DIR (repeatable)")
    r.add_argument("--no-system-fonts", action="store_true",
                   help="do not read the system's fonts (fontconfig's folders)")
    r.add_argument("--font-family", metavar="F",
                   help="the family of text with no font-family (default Times New Roman)")
    for generic in GENERIC_FAMILIES:
        r.add_argument(f"--{generic}-family", metavar="F",
                       help=f"the family that stands for {generic}")


def fonts_of(a):
    """The --font-* options as a `frontend.text.fontdb.FontOptions`; None when none was
    given (the default fonts: the text modules then load only for a document with text)."""
    if not (a.font_dir or a.no_system_fonts or a.font_family
            or any(getattr(a, f"{g.replace('-', '_')}_family") for g in GENERIC_FAMILIES)):
        return None
    from .api import font_options   # numpy and the renderer: not needed to parse arguments
    return font_options(a.font_dir, not a.no_system_fonts, a.font_family, a.serif_family,
                        a.sans_serif_family, a.cursive_family, a.fantasy_family,
                        a.monospace_family)
