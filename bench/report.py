"""Turn a pytest-benchmark JSON file (bench/test_bench_scenes.py) into the Markdown tables of
bench/RESULTS.md.

Input: `python bench/report.py OUT.json`. Output (stdout): per-stage medians in ms for every
tilerast entry; per scene and size the render time of every peer and of tilerast at each
worker count, with tilerast / resvg-cli (below 1.0 is faster than resvg) and the speed-up
of 2 workers over 1. All figures come from the one run in the file.
"""
from __future__ import annotations

import json
import re
import sys
from collections import defaultdict

STAGES = ["parse", "flatten", "setup", "bin", "raster", "encode", "render"]


def _ms(v):
    return f"{v * 1000:.0f}" if v is not None else "-"


def main(path: str) -> None:
    data = json.load(open(path))
    m = data.get("machine_info", {})
    print(f"Run {data.get('datetime', '?')[:19]} on {m.get('cpu', {}).get('brand_raw', '?')}, "
          f"{m.get('cpu', {}).get('count', '?')} CPUs, Python {m.get('python_version', '?')}\n")
    print("| entry | " + " | ".join(STAGES) + " |")
    print("|---|" + "---|" * len(STAGES))
    by_scene: dict = defaultdict(dict)
    for b in data["benchmarks"]:
        info, name = b["extra_info"], b["name"]
        if not name.startswith("test_peer"):
            print(f"| {name.removeprefix('test_')} | "
                  + " | ".join(_ms(info.get(k)) for k in STAGES) + " |")
        s = re.match(r"test_scaling\[(\w+)-(\d+)-(\d+)\]", name)
        p = re.match(r"test_peer\[([\w-]+)-(\w+)-(\d+)\]", name)
        if s:
            by_scene[(s[1], int(s[2]))][f"tilerast {s[3]}w"] = info["render"]
        elif p:
            by_scene[(p[2], int(p[3]))][p[1]] = info["render"]
    cols = sorted({k for v in by_scene.values() for k in v})
    print("\n| scene @ size | " + " | ".join(cols) + " | 1w / resvg | 2w / resvg | 2w speed-up |")
    print("|---|" + "---|" * (len(cols) + 3))
    for (scene, size), v in sorted(by_scene.items()):
        r = v.get("resvg-cli")
        w1, w2 = v.get("tilerast 1w"), v.get("tilerast 2w")
        ratio = lambda x: f"{x / r:.2f}" if x and r else "-"  # noqa: E731
        up = f"{w1 / w2:.2f}" if w1 and w2 else "-"
        print(f"| {scene} @{size} | " + " | ".join(_ms(v.get(c)) for c in cols)
              + f" | {ratio(w1)} | {ratio(w2)} | {up} |")


if __name__ == "__main__":
    main(sys.argv[1])
