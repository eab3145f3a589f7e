"""The conformance metric of ../shared/conformance/README.md, implemented here, and a runner.

Input: the resvg test subset (MANIFEST.tsv, svg + reference png) and a renderer
(svg_path, width, height) -> (H, W, 4) uint8 straight RGBA. Output: one `Result` per test.

Metric: both images premultiplied, 0..255 float; mad = mean absolute difference over all
pixels and channels; bad% = share of pixels whose largest channel difference exceeds 64;
PASS when bad% <= 0.5 and mad <= 1.0. A renderer error counts as a transparent image.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

THRESHOLD = 64.0
MAX_BAD_PCT = 0.5
MAX_MAD = 1.0


@dataclass
class Result:
    path: str
    category: str
    mad: float
    bad_pct: float
    error: str = ""

    @property
    def passed(self) -> bool:
        return self.bad_pct <= MAX_BAD_PCT and self.mad <= MAX_MAD


def premultiplied(rgba: np.ndarray) -> np.ndarray:
    out = rgba.astype(np.float64)
    out[..., :3] *= out[..., 3:4] / 255.0
    return out


def compare(ref: np.ndarray, out: np.ndarray) -> tuple[float, float]:
    d = np.abs(premultiplied(ref) - premultiplied(out))
    return float(d.mean()), float((d.max(axis=-1) > THRESHOLD).mean() * 100.0)


def manifest(root: Path, which: str) -> list[dict]:
    with open(root / "MANIFEST.tsv", newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    if which == "main":
        return [r for r in rows if r["category"] != "gradients"]
    return [r for r in rows if r["category"] == which]


def run(root: Path, render, which: str = "main") -> list[Result]:
    results = []
    for row in manifest(root, which):
        svg = root / row["path"]
        ref = np.asarray(Image.open(svg.with_suffix(".png")).convert("RGBA"))
        h, w = ref.shape[:2]
        err = ""
        try:
            out = np.asarray(render(str(svg), w, h))
            if out.shape != ref.shape:
                err, out = f"size {out.shape[1]}x{out.shape[0]}", np.zeros_like(ref)
        except Exception as e:  # scored as a blank image, as the metric says
            err, out = f"{type(e).__name__}: {e}", np.zeros_like(ref)
        mad, bad = compare(ref, out)
        results.append(Result(row["path"], row["category"], mad, bad, err))
    return results


def table(results: list[Result]) -> str:
    cats = sorted({r.category for r in results})
    lines = [f"{'category':12s} {'n':>4s} {'pass':>5s} {'pass%':>6s}"]
    for cat in cats + ["ALL"]:
        xs = results if cat == "ALL" else [r for r in results if r.category == cat]
        p = sum(r.passed for r in xs)
        lines.append(f"{cat:12s} {len(xs):4d} {p:5d} {100.0 * p / len(xs):5.1f}%")
    return "\n".join(lines)
