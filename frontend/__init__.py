"""The frontend: SVG in (frontend.svg -> frontend.scene.Scene), a CommandList out
(frontend.flatten), and the programs people run: the `tilerast` command (frontend.cli), the
viewer (frontend.viewer) and the Python API (frontend.api.render_svg -> an RGBA array).
"""
