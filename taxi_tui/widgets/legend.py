"""One line under the grid saying what its glyphs mean (colour is never the only cue).

The legend's samples are styled by the same theme variables as the grid, so they always match.
"""

from __future__ import annotations

from textual.content import Content
from textual.widget import Widget

#: Each family's legend: (glyph, style component or "", explanation).
ITEMS = {
    "taxi": (("taxi", "taxi-empty", "empty"), ("taxi●", "taxi-loaded", "carrying"),
             ("●", "passenger", "passenger"), ("★", "destination", "destination"), ("┃", "wall", "wall"),
             ("▐", "bump", "bump")),
    "frozenlake": (("S", "", "start"), ("F", "", "ice"), ("H ○", "", "hole"), ("G ★", "", "goal"),
                   ("@", "agent", "you"), ("▐", "bump", "edge bump")),
    "cliffwalking": (("S", "", "start"), ("C ▒", "", "cliff (-100, back to start)"), ("G", "", "goal"),
                     ("@", "agent", "you"), ("▼", "bump", "fall")),
}


class GridLegend(Widget):
    """The legend for an env family."""

    COMPONENT_CLASSES = {"legend--taxi-empty", "legend--taxi-loaded", "legend--passenger", "legend--destination",
                         "legend--wall", "legend--bump", "legend--agent", "legend--text"}

    DEFAULT_CSS = """
    GridLegend {
        height: auto; padding: 0 1; text-align: center;
        /* A partial style has no background for an "auto" colour ($text-muted) to contrast with. */
        & > .legend--text { color: $foreground 70%; }
        & > .legend--taxi-empty { background: $taxi-empty; color: $taxi-ink; text-style: bold; }
        & > .legend--taxi-loaded { background: $taxi-loaded; color: $taxi-ink; text-style: bold; }
        & > .legend--passenger { color: $taxi-passenger; text-style: bold; }
        & > .legend--destination { color: $taxi-destination; text-style: bold; }
        & > .legend--wall { color: $foreground; text-style: bold; }
        & > .legend--bump { color: $text-error; text-style: bold; }
        & > .legend--agent { background: $accent; color: $taxi-ink; text-style: bold; }
    }
    """

    def __init__(self, family: str, **kwargs) -> None:
        super().__init__(**kwargs)
        self.family = family

    def render(self) -> Content:
        text = self.get_visual_style("legend--text", partial=True)
        parts: list[Content] = []
        for glyph, component, meaning in ITEMS.get(self.family, ITEMS["frozenlake"]):
            style = self.get_visual_style(f"legend--{component}") if component else None
            sample = f" {glyph} " if component in ("taxi-empty", "taxi-loaded", "agent") else glyph
            parts.append(Content.assemble((sample, style) if style else (sample, "bold"), (f" {meaning}", text)))
        return Content("  ").join(parts)
