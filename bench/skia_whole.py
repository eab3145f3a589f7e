"""skia-python's whole process for one SVG, as bench/whole_command.py times it beside
tilerast's and resvg's: interpreter start, `import skia`, SVG parse, render, PNG encode.

Input (argv): IN.svg OUT.png SIZE. Output: OUT.png, SIZE x SIZE, the document scaled to fill
it as resvg's `-w SIZE -h SIZE` does for a square document (the bench scenes are 1024
units square). Text is drawn with skia's own font manager (the system's fonts): skia-python
takes no font folder.
"""
import sys

import skia


def main() -> None:
    svg, out, size = sys.argv[1], sys.argv[2], int(sys.argv[3])
    dom = skia.SVGDOM.MakeFromStream(skia.Stream.MakeFromFile(svg))
    surface = skia.Surface(size, size)
    canvas = surface.getCanvas()
    box = dom.containerSize()
    canvas.scale(size / (box.width() or size), size / (box.height() or size))
    dom.render(canvas)
    surface.flushAndSubmit()
    image = surface.makeImageSnapshot()
    image.save(out, skia.EncodedImageFormat.kPNG)


if __name__ == "__main__":
    main()
