"""The policy map's legend: whose values, which slice, the value of each colour (numbers, not only
colour), and what the glyphs mean."""

from __future__ import annotations

import math

from textual.content import Content
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.engine.rl.env_facts import pickup_words
from taxi_tui.widgets.map_layer import HEAT_CLASSES, MORE_TIED, MapView


def decimals(width: float) -> int:
    """Enough decimals to tell the edges of bins ``width`` apart (1 to 4)."""
    return int(min(4, max(1, -math.floor(math.log10(width)) + 1))) if width > 0 else 1


class MapLegend(Widget):
    """Two lines under the grid while the map is shown. Feed it ``view``."""

    COMPONENT_CLASSES = {*(f"map-legend--{name}" for name in HEAT_CLASSES), "map-legend--text",
                         "map-legend--fresh", "map-legend--end", "map-legend--differs"}

    DEFAULT_CSS = """
    MapLegend {
        height: auto; padding: 0 1; text-align: center;
        /* Drawn with partial styles, which have no background for an "auto" colour such as
           $text-muted to contrast with (it came out white on the light theme): a foreground shade. */
        & > .map-legend--text { color: $foreground 70%; }
        & > .map-legend--heat-0 { background: $taxi-heat-0; color: $foreground; }
        & > .map-legend--heat-1 { background: $taxi-heat-1; color: $foreground; }
        & > .map-legend--heat-2 { background: $taxi-heat-2; color: $foreground; }
        & > .map-legend--heat-3 { background: $taxi-heat-3; color: $foreground; }
        & > .map-legend--heat-4 { background: $taxi-heat-4; color: $foreground; }
        & > .map-legend--fresh { background: $taxi-map-fresh; color: $foreground; }
        & > .map-legend--end { background: $taxi-map-end; color: $foreground; }
        & > .map-legend--differs { color: $text-error; text-style: bold; }
    }
    """

    view: reactive[MapView | None] = reactive(None, always_update=True)

    def render(self) -> Content:
        view = self.view
        if view is None:
            return Content("")
        text = self.get_visual_style("map-legend--text", partial=True)
        where = view.cut.title()
        head = Content.styled(f"Map of {view.source}" + (f": {where}" if where else "") + "\n", text)
        edges = view.edges
        digits = decimals(float(edges[1] - edges[0]))
        bins = [Content.styled(f" {edges[i]:.{digits}f}" + (f"..{edges[i + 1]:.{digits}f} " if i == len(HEAT_CLASSES) - 1
                                                           else " "),
                               self.get_visual_style(f"map-legend--{name}"))
                for i, name in enumerate(HEAT_CLASSES)]
        bins.insert(0, Content.styled("max Q from ", text))
        keys = [Content.styled(" · ", self.get_visual_style("map-legend--fresh")),
                Content.styled(" never updated  ", text),
                Content.styled(" ■ ", self.get_visual_style("map-legend--end")), Content.styled(" ends  ", text)]
        if view.differs is not None:
            keys += [Content.styled("*", self.get_visual_style("map-legend--differs")),
                     Content.styled(" not optimal  ", text)]
        pickup = pickup_words(view.cut.names)

        def keys_line(more: str) -> Content:
            return Content.assemble(*keys, Content.styled(f"arrows: greedy move(s){more}; {pickup}".rstrip("; "), text))

        # What a cell's + means, where it takes no line of its own (at 80x24 the legend would push
        # the goal's last line out of the column).
        line, told = keys_line(""), keys_line(f", {MORE_TIED} more tied")
        width = self.content_size.width
        if width and len(told.wrap(width)) <= len(line.wrap(width)):
            line = told
        return Content.assemble(head, *bins, "\n", line)
