"""One line under the grid saying what its glyphs mean (colour is never the only cue)."""

from __future__ import annotations

from textual.widgets import Static

LEGENDS = {
    "taxi": "[b #000000 on #f5c400] taxi [/] empty  [b #000000 on #2fbf5b] taxi● [/] carrying  "
            "[b #5eb1ff]●[/] passenger  [b #f07cf0]★[/] destination  [b]┃[/] wall  [b $text-error]▐[/] bump",
    "frozenlake": "[b]S[/] start  [b]F[/] ice  [b]H ○[/] hole  [b]G[/] goal  "
                  "[b #000000 on $accent] @ [/] you  [b $text-error]▐[/] edge bump",
    "cliffwalking": "[b]S[/] start  [b]C ▒[/] cliff (-100, back to start)  [b]G[/] goal  "
                    "[b #000000 on $accent] @ [/] you  [b $text-error]▐[/] edge bump",
}


class GridLegend(Static):
    """The legend for an env family."""

    DEFAULT_CSS = """
    GridLegend { height: auto; color: $text-muted; padding: 0 1; text-align: center; }
    """

    def __init__(self, family: str, **kwargs) -> None:
        super().__init__(LEGENDS.get(family, LEGENDS["frozenlake"]), **kwargs)
