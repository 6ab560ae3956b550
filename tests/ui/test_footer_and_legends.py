"""The footer (one widget, :class:`KeyBar`) shows the keys the screen's bindings say, in order, lit
or dimmed; a click presses the key under it; a cut footer says so; v swaps legends."""

from __future__ import annotations

from helpers import SIZE, wait_for

from taxi_tui.app import TaxiApp
from taxi_tui.settings import PlaySettings
from taxi_tui.widgets.key_bar import MORE, KeyBar


def keys_to_show(screen) -> list[tuple[str, bool]]:
    """(action, enabled) of each key the screen's bindings give the footer, in order."""
    firsts = {}
    for active in screen.active_bindings.values():
        if active.binding.show:
            firsts.setdefault(active.binding.action, active.enabled)
    return list(firsts.items())


def bar_shows(bar: KeyBar) -> list[tuple[str, bool]]:
    return [(key.action, key.enabled) for key in bar.keys]


def drive_app(saves) -> TaxiApp:
    return TaxiApp(PlaySettings(seed=0, start_state=328, saves=saves))


async def test_the_footer_follows_the_bindings_and_a_click_presses_the_key_under_it(isolated_saves):
    """v and e change which keys act on every press, a step lights Back and going back dims it."""
    app = drive_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        bar = app.screen.query_one(KeyBar)
        await wait_for(pilot, lambda: bar.drawn, "the footer's keys")
        for key in "evevdb":  # keys hidden and shown again (e, v), lit and dimmed (d steps, b goes back)
            await pilot.press(key)
            await pilot.pause()
            assert bar_shows(bar) == keys_to_show(app.screen), key
        assert "map_passenger" not in dict(bar_shows(bar))  # v twice: the map's keys went with it
        await pilot.press("d")
        await pilot.pause()
        episode = app.screen.session.episode
        steps = episode.tally.timesteps
        spot = next(spot for spot in bar._spots if spot.key.action == "back")
        assert spot.key.enabled
        await pilot.click(KeyBar, offset=(spot.start, 0))
        await pilot.pause()
        assert episode.tally.timesteps == steps - 1
        await pilot.hover(KeyBar, offset=(spot.start, 0))
        assert bar.tooltip == spot.key.tooltip or bar.tooltip is None and not spot.key.tooltip


async def test_an_app_without_focus_shows_its_keys_from_the_start(isolated_saves):
    """A browser tab loads without focus: Textual's Footer stayed empty there until a key."""
    app = drive_app(isolated_saves)
    app.set_reactive(TaxiApp.app_focus, False)  # as a tab that loads without focus
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert app.screen.query_one(KeyBar).drawn


async def test_a_cut_footer_starts_with_help_and_quit_and_ends_with_a_mark(isolated_saves):
    # The drive screen's footer, cut short at 120 columns, had ended before its ? and q, and cut
    # its last key in the middle of a word with nothing to say that more keys were left out.
    app = drive_app(isolated_saves)
    async with app.run_test(size=(80, 24)) as pilot:
        bar = app.screen.query_one(KeyBar)
        await wait_for(pilot, lambda: bar.drawn, "the footer's keys")
        assert [key.action for key in bar.drawn[:2]] == ["help", "quit"]
        line = bar.render().plain
        assert len(line) <= 80 and line.rstrip().endswith(MORE) and len(bar.drawn) < len(bar.keys)
        last = bar.drawn[-1]
        assert f"{last.display} {last.description} {MORE}" in line  # whole keys only


async def test_v_swaps_the_grids_legend_for_the_maps_and_back(isolated_saves):
    """The swap is a class on each legend (a class on the dashboard restyled all of it per v)."""
    from taxi_tui.widgets.legend import GridLegend
    from taxi_tui.widgets.map_legend import MapLegend

    app = drive_app(isolated_saves)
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


async def test_a_footer_narrower_than_its_palette_key_draws_what_fits(isolated_saves):
    from test_learn_screen import learn_app

    app = learn_app(isolated_saves)  # a screen with the palette's key
    async with app.run_test(size=SIZE) as pilot:
        bar = app.screen.query_one(KeyBar)
        await wait_for(pilot, lambda: bar.drawn, "the footer's keys")
        assert bar.drawn[-1].action == "command_palette"
        for width in (1, 3, 12, 16):
            bar.styles.width = width
            await pilot.pause()
            line = bar.render().plain
            assert len(line) <= width and (width < 7 or line.startswith("? Help"))  # help before the palette


async def test_a_click_on_a_grouped_key_or_the_palettes_presses_that_key():
    from textual.app import App
    from textual.binding import Binding
    from textual.screen import Screen

    group = Binding.Group("Pair", compact=True)
    pressed = []

    class Keys(Screen):
        BINDINGS = [Binding("a", "press('a')", "Alone"), Binding("x", "press('x')", "X", group=group),
                    Binding("y", "press('y')", "Y", group=group)]

        def compose(self):
            yield KeyBar()

        def action_press(self, key: str) -> None:
            pressed.append(key)

    app = App()
    async with app.run_test(size=(60, 6)) as pilot:
        screen = Keys()
        await app.push_screen(screen)
        bar = screen.query_one(KeyBar)
        await wait_for(pilot, lambda: bar.drawn, "the bar's keys")
        assert bar.render().plain.startswith("a Alone  xy Pair ")
        for spot in bar._spots[:3]:
            await pilot.click(KeyBar, offset=(spot.end - 1, 0))  # the last cell of each key
            await pilot.pause()
        assert pressed == ["a", "x", "y"]
        palette = bar._spots[-1]
        assert palette.key.action == "command_palette" and palette.end == 60
        await pilot.click(KeyBar, offset=(palette.start, 0))
        await pilot.pause()
        assert app.screen is not screen  # the palette opened
