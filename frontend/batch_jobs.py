"""Directory mode's inputs: folders, glob patterns, files and --jobs-from lists, as jobs.

Input: the inputs of `tilerast render` (directories, glob patterns, files, or a list of
paths from --jobs-from) and an output folder. Output: `find_jobs` gives (source, destination)
pairs, each destination the input's path relative to its root (a directory, a pattern's
folder, the list's common folder) below the output folder with .png, each named once, and
how many were skipped as existing; `BatchUsageError` when they name nothing to render or
the output cannot hold them.
"""
from __future__ import annotations

import glob
import os
from pathlib import Path

SUFFIXES = (".svg", ".svgz")


class BatchUsageError(ValueError):
    """Inputs that name no file to render, or an output that cannot hold them."""


def is_pattern(text: str) -> bool:
    return any(c in text for c in "*?[")


def _svgs_below(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.suffix.lower() in SUFFIXES and p.is_file())


def find_jobs(inputs: list[str], out: Path, jobs_from: str | None = None,
              skip_existing: bool = False) -> tuple[list[tuple[Path, Path]], int]:
    """(source, destination) pairs for the inputs, and how many were skipped as existing."""
    if out.exists() and not out.is_dir():
        raise BatchUsageError(f"{out} is a file; the output of several files must be a folder")
    pairs: list[tuple[Path, Path]] = []
    for text in inputs:
        if is_pattern(text):
            fixed = []   # the pattern's folder: its parts before the first with a wildcard
            for part in Path(text).parts:
                if is_pattern(part):
                    break
                fixed.append(part)
            root = Path(*fixed) if fixed else Path(".")
            files = sorted(Path(p) for p in glob.glob(text, recursive=True)
                           if Path(p).is_file())
            pairs += [(f, f.relative_to(root)) for f in files]
        elif Path(text).is_dir():
            pairs += [(f, f.relative_to(text)) for f in _svgs_below(Path(text))]
        elif Path(text).is_file():
            pairs.append((Path(text), Path(Path(text).name)))
        else:
            raise BatchUsageError(f"{text}: no such file or folder")
    if jobs_from is not None:
        lines = Path(jobs_from).read_text().splitlines()
        files = [Path(t.strip()) for t in lines if t.strip() and not t.lstrip().startswith("#")]
        if files:
            root = Path(os.path.commonpath([f.resolve().parent for f in files]))
            pairs += [(f, f.resolve().relative_to(root)) for f in files]
    if not pairs:
        raise BatchUsageError("no .svg files to render in " + ", ".join(
            inputs + ([jobs_from] if jobs_from else [])))
    jobs, seen = [], set()
    for src, rel in pairs:
        dst = out / rel.with_suffix(".png")
        if dst in seen:
            continue   # named twice (a folder and a pattern over it): rendered once
        seen.add(dst)
        jobs.append((src, dst))
    if skip_existing:
        kept = [(s, d) for s, d in jobs if not d.exists()]
        return kept, len(jobs) - len(kept)
    return jobs, 0
