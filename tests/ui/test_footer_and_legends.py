"""The footer keeps its widgets when a refresh of the bindings shows the same keys (a rebuild
mounts a widget per key: a burst of keys once spent a third of its time there); v swaps legends."""

from __future__ import annotations

from helpers import SIZE
from textual.dom import DOMNode

from taxi_tui.app import TaxiApp
from taxi_tui.settings import PlaySettings
from taxi_tui.widgets.key_footer import KeyFooter


async def test_the_footer_is_rebuilt_only_when_its_keys_change(isolated_saves, monkeypatch):
    """A rebuild styles each new key once, as it is mounted (Textual's compact keys were styled a
    second time by their watcher, a lesson's page turn spent a twentieth of its time there)."""
    restyled = []
    add_class = DOMNode.add_class

    def counted(node, *names, **kwargs):
        if kwargs.get("update", True) and not node.has_class(*names):
            restyled.append((type(node).__name__, names))
        return add_class(node, *names, **kwargs)

    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        footer = app.screen.query_one(KeyFooter)
        shown = list(footer.children)
        assert shown
        for _ in range(3):
            app.screen.refresh_bindings()
            await pilot.pause()
        assert list(footer.children) == shown  # the same widgets: nothing was rebuilt
        monkeypatch.setattr(DOMNode, "add_class", counted)
        await pilot.press("v")  # the map's keys appear
        await pilot.pause()
        assert list(footer.children) != shown
        assert "map_passenger" in {key.action for key in footer.query("FooterKey")}
        assert ("FooterKey", ("-compact",)) not in restyled


async def test_an_app_without_focus_shows_its_keys_from_the_start(isolated_saves):
    """A browser tab loads without focus: Textual's Footer stayed empty there until a key."""
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves))
    app.set_reactive(TaxiApp.app_focus, False)  # as a tab that loads without focus
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.pause()
        assert app.screen.query_one(KeyFooter).query("FooterKey")


async def test_v_swaps_the_grids_legend_for_the_maps_and_back(isolated_saves):
    """The swap is a class on each legend (a class on the dashboard restyled all of it per v)."""
    from taxi_tui.widgets.legend import GridLegend
    from taxi_tui.widgets.map_legend import MapLegend

    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        grid_legend = app.screen.query_one(GridLegend)
        assert grid_legend.display and not app.screen.query(MapLegend)
        await pilot.press("v")
        await pilot.pause()
        assert app.screen.query_one(MapLegend).display and not grid_legend.display
        await pilot.press("v")
        await pilot.pause()
        assert grid_legend.display and not app.screen.query_one(MapLegend).display
        await pilot.press("W")  # the lake editor, on Taxi: says what it is for (it once did nothing)
        assert any("W draws FrozenLake maps" in n.message for n in app._notifications)
