"""The Q-values panel keeps a row per action at any width it is given: a row wider than the panel
wrapped, and the rows after it fell out of the panel (pickup and dropoff, after a delivery)."""

from __future__ import annotations

import pytest
from textual.app import App, ComposeResult

from taxi_tui.widgets.q_values import TIED, TIED_SHORT, QValues

ACTIONS = ("south", "north", "east", "west", "pickup", "dropoff")


class PanelApp(App):
    def __init__(self, width: int) -> None:
        super().__init__()
        self.width = width

    def compose(self) -> ComposeResult:
        panel = QValues(ACTIONS)
        panel.styles.width = self.width
        yield panel


@pytest.mark.parametrize(("width", "mark"), [(37, TIED_SHORT), (48, TIED)])
async def test_a_tie_of_every_action_is_a_row_each_at_the_width_it_has(width, mark):
    app = PanelApp(width)
    async with app.run_test(size=(80, 20)) as pilot:
        panel = app.query_one(QValues)
        panel.values, panel.state = (0.0,) * 6, 0
        await pilot.pause()
        await pilot.pause()
        lines = [line.plain for line in panel.render().split("\n")]
        assert len(lines) == 7 and all(len(line) <= panel.content_size.width for line in lines)
        assert all(line.endswith(mark) for line in lines[:6])
        assert panel.size.height == 7 and panel.outer_size.height == 9  # every row, the border around them
