"""Finding fonts and choosing one for a text span.

Input: `FontOptions` (extra folders, whether to read the system's fonts, the default and the
generic families: the `--font-*` options of the CLI and the `font_*` keywords of the API).
Output: `font_database(options)` -> a `FontDB` (cached per options: a process scans its
folders once), whose `query(families, weight, style, stretch)` returns a loaded
`frontend.text.face.Face` or None, and `fallback(char, used, base)` a face that has `char`.

The system's fonts are the folders fontconfig reads: the `<dir>` entries of
/etc/fonts/fonts.conf and /etc/fonts/conf.d/*.conf (read as XML, no C library), and the
usual per-user folders. Files are scanned in sorted path order, so a fallback is the same on
every run. A file that is not a font (or is corrupt) is skipped with one warning when it is
in a folder given with --font-dir; system folders are scanned quietly.

Matching follows CSS Fonts level 3 (section 5.2) as fontdb implements it for resvg: the
first family of the list that has any face wins; among its faces, font-stretch, then
font-style (italic > oblique > normal for italic, ...), then font-weight (400 tries 500
first, 500 tries 400, lighter weights look lighter first, bolder ones bolder first) narrow
the set. After the listed families comes `serif`, as in resvg.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass
from functools import lru_cache

from .sfnt import FaceInfo, read_faces

GENERICS = ("serif", "sans-serif", "cursive", "fantasy", "monospace")
# When no family is given for a generic, the first of these that is installed stands in;
# the first names are resvg's own defaults.
_GENERIC_CANDIDATES = {
    "serif": ("Times New Roman", "DejaVu Serif", "Liberation Serif", "Noto Serif",
              "FreeSerif"),
    "sans-serif": ("Arial", "DejaVu Sans", "Liberation Sans", "Noto Sans", "FreeSans"),
    "cursive": ("Comic Sans MS", "URW Chancery L", "Z003"),
    "fantasy": ("Impact", "Sedgwick Ave Display"),
    "monospace": ("Courier New", "DejaVu Sans Mono", "Liberation Mono", "Noto Mono",
                  "FreeMono"),
}
_FONT_EXT = (".ttf", ".otf", ".ttc", ".otc")
_STYLE_PREFERENCE = {"italic": ("italic", "oblique", "normal"),
                     "oblique": ("oblique", "italic", "normal"),
                     "normal": ("normal", "oblique", "italic")}


@dataclass(frozen=True)
class FontOptions:
    font_dirs: tuple = ()
    system_fonts: bool = True
    font_family: str = "Times New Roman"
    serif_family: str | None = None
    sans_serif_family: str | None = None
    cursive_family: str | None = None
    fantasy_family: str | None = None
    monospace_family: str | None = None

    def generic(self, name: str) -> str | None:
        return getattr(self, name.replace("-", "_") + "_family")


def system_font_dirs() -> list[str]:
    """The folders fontconfig reads, from its configuration, plus the usual user folders."""
    home = os.path.expanduser("~")
    xdg = os.environ.get("XDG_DATA_HOME") or os.path.join(home, ".local", "share")
    dirs = []
    confs = ["/etc/fonts/fonts.conf"]
    confd = "/etc/fonts/conf.d"
    if os.path.isdir(confd):
        confs += [os.path.join(confd, n) for n in sorted(os.listdir(confd)) if n.endswith(".conf")]
    for conf in confs:
        try:
            with open(conf, encoding="utf-8", errors="replace") as f:
                text = f.read()
        except OSError:
            continue
        for attrs, d in re.findall(r"<dir\b([^>]*)>\s*([^<]+?)\s*</dir>", text):
            if 'prefix="xdg"' in attrs:
                d = os.path.join(xdg, d)
            dirs.append(os.path.expanduser(d))
    dirs += ["/usr/share/fonts", "/usr/local/share/fonts", os.path.join(home, ".fonts"),
             os.path.join(xdg, "fonts"), "/Library/Fonts", "/System/Library/Fonts",
             os.path.join(home, "Library", "Fonts")]
    windir = os.environ.get("WINDIR")
    if windir:
        dirs.append(os.path.join(windir, "Fonts"))
    seen, out = set(), []
    for d in dirs:
        real = os.path.realpath(d)
        if real not in seen and os.path.isdir(real):
            seen.add(real)
            out.append(real)
    return out


def _font_files(folder: str) -> list[str]:
    found = []
    for dirpath, _, files in os.walk(folder, followlinks=True):
        found += [os.path.join(dirpath, n) for n in files if n.lower().endswith(_FONT_EXT)]
    return found


class FontDB:
    def __init__(self, options: FontOptions):
        self.options = options
        self.warnings: list[str] = []
        self.faces: list[FaceInfo] = []
        self._loaded: dict = {}
        files, quiet = [], set()
        for d in options.font_dirs:
            if not os.path.isdir(d):
                self.warnings.append("font folder '%s' not found" % d)
                continue
            files += sorted(_font_files(d))
        if options.system_fonts:
            for d in system_font_dirs():
                more = sorted(_font_files(d))
                files += more
                quiet.update(more)
        seen = set()
        for path in files:
            real = os.path.realpath(path)
            if real in seen:
                continue
            seen.add(real)
            try:
                self.faces += read_faces(real)
            except (OSError, ValueError, UnicodeDecodeError) as exc:
                if path not in quiet:
                    self.warnings.append("font file '%s' skipped: %s"
                                         % (os.path.basename(path), exc))
        if not self.faces:
            self.warnings.append("no fonts found: text is not rendered")
        self._by_family: dict = {}
        for info in self.faces:
            for fam in info.families:
                self._by_family.setdefault(fam.casefold(), []).append(info)

    # -------------------------------------------------------------- families
    def family_name(self, family: str) -> str:
        """A named family as it is, a generic one as the family that stands for it."""
        if family not in GENERICS:
            return family
        named = self.options.generic(family)
        if named:
            return named
        for cand in _GENERIC_CANDIDATES[family]:
            if cand.casefold() in self._by_family:
                return cand
        return _GENERIC_CANDIDATES[family][0]

    def load(self, info: FaceInfo):
        """The loaded face for `info`, or None (with a warning) when it cannot be read."""
        key = (info.path, info.index)
        if key not in self._loaded:
            from .face import Face, FaceError
            try:
                self._loaded[key] = Face(info)
            except FaceError as exc:
                self.warnings.append(str(exc))
                self._loaded[key] = None
        return self._loaded[key]

    def query(self, families: list[str], weight: int, style: str, stretch: int):
        """The best face of the first family that has one (serif after the list)."""
        for family in list(families) + ["serif"]:
            cands = self._by_family.get(self.family_name(family).casefold())
            while cands:
                best = best_match(cands, weight, style, stretch)
                face = self.load(best)
                if face is not None:
                    return face
                cands = [c for c in cands if c is not best]   # a broken file: the next best
        return None

    def any_face(self):
        """Some readable face, for text whose families all miss (the last resort)."""
        for info in self.faces:
            face = self.load(info)
            if face is not None:
                return face
        return None

    def fallback(self, char: str, used: list, base):
        """The first face (in scan order) not in `used` that has `char`, skipping faces
        whose style, weight and stretch all differ from `base`'s (fontdb's rule)."""
        b = base.info
        for info in self.faces:
            if (info.path, info.index) in used:
                continue
            if info.style != b.style and info.weight != b.weight and info.stretch != b.stretch:
                continue
            face = self.load(info)
            if face is not None and face.has_char(char):
                return face
        return None


def best_match(cands: list[FaceInfo], weight: int, style: str, stretch: int) -> FaceInfo:
    """CSS Fonts 3 section 5.2 step 4: stretch, then style, then weight."""
    stretches = {c.stretch for c in cands}
    if stretch in stretches:
        want = stretch
    else:
        narrower = [s for s in stretches if s < stretch]
        wider = [s for s in stretches if s > stretch]
        if stretch <= 5:
            want = max(narrower) if narrower else min(wider)
        else:
            want = min(wider) if wider else max(narrower)
    cands = [c for c in cands if c.stretch == want]
    styles = {c.style for c in cands}
    want_style = next(s for s in _STYLE_PREFERENCE.get(style, _STYLE_PREFERENCE["normal"])
                      if s in styles)
    cands = [c for c in cands if c.style == want_style]
    weights = {c.weight for c in cands}
    if weight in weights:
        w = weight
    elif 400 <= weight < 450 and 500 in weights:
        w = 500
    elif 450 <= weight <= 500 and 400 in weights:
        w = 400
    else:
        lighter = [x for x in weights if x <= weight]
        heavier = [x for x in weights if x >= weight]
        if weight <= 500:
            w = max(lighter) if lighter else min(heavier)
        else:
            w = min(heavier) if heavier else max(lighter)
    return next(c for c in cands if c.weight == w)


@lru_cache(maxsize=8)
def font_database(options: FontOptions) -> FontDB:
    return FontDB(options)
