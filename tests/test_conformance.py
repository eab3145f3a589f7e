"""The external conformance set (a subset of resvg's suite) with its own metric: sRGB
blending, 4x4 samples, transparent background, the reference fonts (../shared/fonts). Fails if the pass count drops below the floor
recorded in tests/conformance_floor.json; prints the table per category."""
from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import numpy as np

from frontend.api import render_for_conformance

from . import conformance
from .shared_data import CONFORMANCE, FONTS, REFERENCE_FONTS, require

FLOOR = json.loads((Path(__file__).with_name("conformance_floor.json")).read_text())


def test_conformance_main_set_meets_floor(capsys):
    root = require(CONFORMANCE)
    require(FONTS)
    results = conformance.run(root, partial(render_for_conformance, **REFERENCE_FONTS), "main")
    passed = sum(r.passed for r in results)
    with capsys.disabled():
        print("\nconformance (main set, 4x4, srgb)\n" + conformance.table(results))
        for r in results:
            if not r.passed:
                print(f"  FAIL mad={r.mad:6.2f} bad={r.bad_pct:6.2f}% {r.path} {r.error}")
    assert passed >= FLOOR["main"], f"{passed} passed, floor is {FLOOR['main']}"


def test_metric_matches_its_definition():
    ref = np.zeros((10, 10, 4), np.uint8)
    out = ref.copy()
    out[0, 0] = (255, 255, 255, 255)          # one pixel fully off: 1% bad
    mad, bad = conformance.compare(ref, out)
    assert bad == 1.0 and abs(mad - 255.0 / 100.0) < 1e-12
    half = ref.copy()
    half[..., 3] = 128
    half[..., 0] = 255                          # premultiplied red = 128
    mad, bad = conformance.compare(ref, half)
    assert bad == 100.0 and abs(mad - (128 + 128) / 4) < 1e-9



