"""The conformance metric of ../shared/conformance/README.md, implemented here, and a runner.

Input: the resvg test subset (MANIFEST.tsv, svg + reference png) and a renderer
(svg_path, width, height) -> (H, W, 4) uint8 straight RGBA. Output: one `Result` per test.

Metric: both images premultiplied, 0..255 float; mad = mean absolute difference over all
pixels and channels; bad% = share of pixels whose largest channel difference exceeds 64;
PASS when bad% <= 0.5 and mad <= 1.0. A renderer error counts as a transparent image.
"""
from __future__ import annotations

import csv
import io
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


def resvg_supersampled(path: Path, zoom: float, w: int, h: int, k: int = 8) -> np.ndarray:
    """A conflation-free reference: resvg (resvg-py) renders `path` aliased (crisp_edges:
    one sample at each pixel centre) at k x zoom, and a k x k box in premultiplied space takes
    it to (h, w), as ../shared/conformance/compare.py's render_resvg_ssaa does. Straight
    RGBA bytes. resvg rounds its zoomed size itself: a last part-row or column of samples
    beyond k x (w, h) is cut, a missing one left transparent."""
    import resvg_py
    text = path.read_text(encoding="utf-8", errors="replace")
    if "xlink:" in text and "xmlns:xlink" not in text:   # resvg refuses the undeclared prefix
        text = text.replace("<svg", '<svg xmlns:xlink="http://www.w3.org/1999/xlink"', 1)
    png = resvg_py.svg_to_bytes(svg_string=text, zoom=k * zoom, resources_dir=str(path.parent),
                                shape_rendering="crisp_edges")
    big = np.asarray(Image.open(io.BytesIO(bytes(png))).convert("RGBA"))
    if abs(big.shape[0] - h * k) > 1 or abs(big.shape[1] - w * k) > 1:
        raise ValueError(f"resvg made {big.shape[1]}x{big.shape[0]}, not {w * k}x{h * k}")
    out = np.zeros((h, w, 4))
    band = max(1, (1 << 22) // (w * k * k))   # output rows a step: ~64 MB of float32 samples
    for y0 in range(0, h, band):
        rows = np.zeros((min(band, h - y0) * k, w * k, 4), np.float32)
        part = big[y0 * k:(y0 + len(rows) // k) * k, :w * k]
        rows[:len(part), :part.shape[1]] = part
        rows[..., :3] *= rows[..., 3:4] * np.float32(1 / 255)
        out[y0:y0 + len(rows) // k] = rows.reshape(-1, k, w, k, 4).sum(axis=(1, 3),
                                                                       dtype=np.float64)
    out /= k * k
    a = out[..., 3:4]
    rgb = np.where(a > 0, out[..., :3] * 255.0 / np.maximum(a, 1e-9), 0)
    return np.clip(np.round(np.concatenate([rgb, a], -1)), 0, 255).astype(np.uint8)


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
