"""A plain document pays only for what it uses: a whole `tilerast render` of one rectangle, in a
fresh interpreter, imports none of the packages that only text, CSS, filters' extras, directory
mode, a tile pool or other image formats need (they load at their point of use): not the font
database nor its font-file reader (default fonts are not looked up without text), not the
tile pool nor multiprocessing (a frame this small is drawn in-process), not concurrent.futures
(PNG bands and canvas bands on threads).

Input: a one-rectangle SVG written to a temporary folder; output: the top-level package names
in the child's sys.modules after the command ran, printed by the child.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FEATURE_PACKAGES = ("uharfbuzz", "fontTools", "tinycss2", "cssselect2", "dask", "distributed",
                    "tqdm", "tifffile", "PIL", "multiprocessing", "concurrent")
FEATURE_MODULES = ("frontend.text.build", "frontend.filters.chain",
                   "frontend.svg.filter_primitives", "frontend.text.fontdb",
                   "frontend.text.sfnt", "tilerast.pool")
# A render of one file ends its process at once (frontend.cli._exit_now, os._exit): the
# modules are printed there, or after main where it returns
CHILD = """
import os, runpy, sys
sys.argv = ["tilerast", "render", sys.argv[1], "-o", sys.argv[2]]
exit_now = os._exit
def noted_exit(rc):
    print(" ".join(sorted(sys.modules)), flush=True)
    exit_now(rc)
os._exit = noted_exit
try:
    runpy.run_module("frontend.cli", run_name="__main__")
except SystemExit as e:
    assert not e.code, e.code
print(" ".join(sorted(sys.modules)))
"""


def test_a_plain_rectangle_imports_no_feature_package(tmp_path):
    svg = tmp_path / "rect.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="8" height="8">'
                   '<rect x="1" y="1" width="5" height="5" fill="#369"/></svg>')
    out = tmp_path / "rect.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    r = subprocess.run([sys.executable, "-c", CHILD, str(svg), str(out)], env=env, cwd=REPO,
                       capture_output=True, text=True, timeout=1800)   # a hang guard only
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 0
    loaded = set(r.stdout.split())
    assert "frontend.svg.resolve" in loaded   # the render ran through the frontend
    assert {m.split(".")[0] for m in loaded} & set(FEATURE_PACKAGES) == set()
    assert loaded & set(FEATURE_MODULES) == set()
