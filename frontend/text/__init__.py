"""Text: SVG <text> into scene paths.

The stages, one module each: `properties` (the text properties the style cascade keeps),
`sfnt` (a font file's names and style, read without loading it), `fontdb` (finding fonts
and matching families as CSS Fonts 3 says), `face` (one loaded font: metrics, shaping with
HarfBuzz, outlines from fontTools, cached), `tree` (the element subtree and its white
space), `chunks` (text chunks and spans, positions, usvg's rules), `bidi` (visual runs),
`shaping` (chunks into glyph clusters, font fallback), `layout` (clusters placed: spacing,
anchors, baselines, decorations), `textpath` (lengths along a path, as kurbo measures them),
`colr` (COLR colour glyphs as SVG documents), `color` (colour glyphs: COLR, SVG and
bitmaps) and `build` (the laid-out spans into scene Shapes).
"""
