"""The second conformance set (../shared/conformance/resvg2: clip paths, masks, blend modes,
CSS, markers, dashes, patterns, text, filters), one test per category, each failing if its
pass count drops below the floor in tests/conformance_floor.json (`resvg2_<category>`).
Same metric and renderer form as tests/test_conformance.py: sRGB blending, 4x4 samples, with
the fonts the references were made with (../shared/fonts) and no system fonts."""
from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import pytest

from frontend.api import render_for_conformance

from . import conformance
from .shared_data import CONFORMANCE2, FONTS, REFERENCE_FONTS, require

FLOOR = json.loads((Path(__file__).with_name("conformance_floor.json")).read_text())
CATEGORIES = ("masking", "structure2", "text", "filters")


@pytest.mark.parametrize("category", CATEGORIES)
def test_conformance2_category_meets_floor(category, capsys):
    root = require(CONFORMANCE2)
    require(FONTS)
    render = partial(render_for_conformance, **REFERENCE_FONTS)
    results = conformance.run(root, render, category)
    assert results, f"no tests of category {category} in {root / 'MANIFEST.tsv'}"
    passed = sum(r.passed for r in results)
    with capsys.disabled():
        print(f"\nconformance resvg2/{category} (4x4, srgb)\n" + conformance.table(results))
        for r in results:
            if not r.passed:
                print(f"  FAIL mad={r.mad:6.2f} bad={r.bad_pct:6.2f}% {r.path} {r.error}")
    floor = FLOOR[f"resvg2_{category}"]
    assert passed >= floor, f"{category}: {passed} passed, floor is {floor}"
