"""Pictures for slides and handouts: replays as GIF, asciinema cast or SVG, the policy map and the
learning curves as SVG (or PNG), drawn in a theme's colours.

A picture is first a :class:`~taxi_tui.export.scene.Scene` (rectangles, lines, text), so the GIF's
frames and the SVG are one drawing painted twice (:mod:`~taxi_tui.export.raster` with Pillow,
:mod:`~taxi_tui.export.vector` as SVG text). Pillow is imported only when a raster is painted.
"""
