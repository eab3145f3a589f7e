"""Text: SVG <text> into scene paths.

The stages, one module each: `properties` (the text properties the style cascade keeps),
`sfnt` (a font file's names and style, read without loading it), `fontdb` (finding fonts
and matching families as CSS Fonts 3 says), `face` (one loaded font: metrics, shaping with
HarfBuzz, outlines from fontTools, cached), `chunks` (the element tree into text chunks and
spans, resvg's rules for white space and positions), `layout` (chunks into positioned glyph
clusters), `textpath` (glyphs along a path) and `build` (clusters into scene Shapes).
"""
