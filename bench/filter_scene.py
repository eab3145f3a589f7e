"""The scenes of the filter benchmark (bench only): 500 shapes, each with the filter a
Figma export writes for a drop shadow; and a few large blurred shapes.

Input: a shape count, a canvas size and a seed. Output: `drop_shadow_svg(...)` and
`big_blur_svg(...)` -> the SVG text. Each shape (a rounded rect or a circle, 40-360 px) gets its own filter, in user space
with a region grown by the shadow's reach, as Figma exports it: feFlood (transparent),
feColorMatrix (SourceAlpha to hard alpha), feOffset, feGaussianBlur (σ 4..24), feComposite
out, feColorMatrix (the shadow's colour and opacity), feBlend twice. The large ones: 8
translucent shapes of 1000-2400 px, each blurred (σ 8..40) over its own region, the size
of a background glow; each blur is millions of pixels, the work frontend.filters.bands
spreads over the pool (the drop shadows are too small for it, and their flatten already
runs in parts on forked processes).

    python bench/filter_scene.py [big] > scene.svg
"""
from __future__ import annotations

import random
import sys

_FILTER = ('<filter id="f{i}" x="{fx:.1f}" y="{fy:.1f}" width="{fw:.1f}" height="{fh:.1f}" '
           'filterUnits="userSpaceOnUse" color-interpolation-filters="sRGB">'
           '<feFlood flood-opacity="0" result="BackgroundImageFix"/>'
           '<feColorMatrix in="SourceAlpha" type="matrix" values="0 0 0 0 0 0 0 0 0 0 0 0 0 '
           '0 0 0 0 0 127 0" result="hardAlpha"/>'
           '<feOffset dx="{dx}" dy="{dy}"/><feGaussianBlur stdDeviation="{s}"/>'
           '<feComposite in2="hardAlpha" operator="out"/>'
           '<feColorMatrix type="matrix" values="0 0 0 0 {r:.3f} 0 0 0 0 {g:.3f} 0 0 0 0 '
           '{b:.3f} 0 0 0 {a:.2f} 0"/>'
           '<feBlend mode="normal" in2="BackgroundImageFix" result="effect1_dropShadow"/>'
           '<feBlend mode="normal" in="SourceGraphic" in2="effect1_dropShadow" '
           'result="shape"/></filter>')


def drop_shadow_svg(count: int = 500, size: int = 4096, seed: int = 23) -> str:
    rnd = random.Random(seed)
    defs, shapes = [], []
    for i in range(count):
        w, h = rnd.uniform(40, 360), rnd.uniform(40, 360)
        x, y = rnd.uniform(0, size - w), rnd.uniform(0, size - h)
        s = rnd.randint(4, 24)
        dx, dy = rnd.randint(-8, 8), rnd.randint(0, 16)
        reach = 3 * s + max(abs(dx), abs(dy))
        defs.append(_FILTER.format(i=i, fx=x - reach, fy=y - reach, fw=w + 2 * reach,
                                   fh=h + 2 * reach, dx=dx, dy=dy, s=s, r=rnd.random() * 0.3,
                                   g=rnd.random() * 0.3, b=rnd.random() * 0.3,
                                   a=rnd.uniform(0.15, 0.5)))
        fill = "#%06x" % rnd.randrange(1 << 24)
        if rnd.random() < 0.5:
            shapes.append('<rect filter="url(#f%d)" x="%.1f" y="%.1f" width="%.1f" '
                          'height="%.1f" rx="12" fill="%s"/>' % (i, x, y, w, h, fill))
        else:
            r = min(w, h) / 2
            shapes.append('<circle filter="url(#f%d)" cx="%.1f" cy="%.1f" r="%.1f" '
                          'fill="%s"/>' % (i, x + w / 2, y + h / 2, r, fill))
    return ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d">'
            '<rect width="%d" height="%d" fill="#f4f4f4"/><defs>%s</defs>%s</svg>'
            % (size, size, size, size, size, size, "".join(defs), "".join(shapes)))


def big_blur_svg(count: int = 8, size: int = 4096, seed: int = 23) -> str:
    rnd = random.Random(seed)
    defs, shapes = [], []
    for i in range(count):
        w, h = rnd.uniform(1000, 2400), rnd.uniform(1000, 2400)
        x, y = rnd.uniform(-200, size - w + 200), rnd.uniform(-200, size - h + 200)
        s = rnd.randint(8, 40)
        defs.append('<filter id="b%d" x="%.1f" y="%.1f" width="%.1f" height="%.1f" '
                    'filterUnits="userSpaceOnUse"><feGaussianBlur stdDeviation="%d"/>'
                    '</filter>' % (i, x - 3 * s, y - 3 * s, w + 6 * s, h + 6 * s, s))
        fill = "#%06x" % rnd.randrange(1 << 24)
        shapes.append('<ellipse filter="url(#b%d)" cx="%.1f" cy="%.1f" rx="%.1f" ry="%.1f" '
                      'fill="%s" fill-opacity="0.6"/>' % (i, x + w / 2, y + h / 2, w / 2,
                                                         h / 2, fill))
    return ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d">'
            '<rect width="%d" height="%d" fill="#f4f4f4"/><defs>%s</defs>%s</svg>'
            % (size, size, size, size, size, size, "".join(defs), "".join(shapes)))


SCENES = {"drop-shadows": lambda: drop_shadow_svg(500, 4096), "big": big_blur_svg}

if __name__ == "__main__":
    sys.stdout.write(SCENES["big" if sys.argv[1:] == ["big"] else "drop-shadows"]())
