"""The footer keeps its widgets when a refresh of the bindings shows the same keys (a rebuild
mounts a widget per key: a burst of keys once spent a third of its time there); v swaps legends."""

from __future__ import annotations

from helpers import SIZE, wait_for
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
        footer = app.screen.query_one(KeyFooter)
        await wait_for(pilot, lambda: list(footer.children), "the footer's keys")  # a loaded machine: frames later
        shown = list(footer.children)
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


def drawn(key, footer) -> bool:
    """Whether ``key`` is drawn: neither it nor its group is hidden."""
    node = key
    while node is not footer:
        if not node.display:
            return False
        node = node.parent
    return True


def footer_shows(footer) -> list[tuple[str, bool]]:
    """(action, enabled) of each key the footer draws, in order."""
    return [(key.action, not key.has_class("-disabled")) for key in footer.query("FooterKey") if drawn(key, footer)]


def keys_to_show(screen) -> list[tuple[str, bool]]:
    """(action, enabled) of each key the screen's bindings give the footer, in order."""
    firsts = {}
    for active in screen.active_bindings.values():
        if active.binding.show:
            firsts.setdefault(active.binding.action, active.enabled)
    return list(firsts.items())


def count_rebuilds(monkeypatch) -> list[KeyFooter]:
    """The footers rebuilt from now on, one entry per rebuild."""
    rebuilt = []
    recompose = KeyFooter.recompose

    async def counted(self):
        rebuilt.append(self)
        return await recompose(self)

    monkeypatch.setattr(KeyFooter, "recompose", counted)
    return rebuilt


async def test_a_burst_of_binding_changes_rebuilds_the_footer_only_for_keys_it_never_showed(isolated_saves, monkeypatch):
    """v and e change which keys act on every press, a step lights Back and going back dims it:
    the footer was rebuilt for each (its ~25 widgets unmounted and mounted again), more than half
    of what such a key cost. Once it holds the keys (the map's shown once), it shows, hides, dims
    and lights them in place, drawing what the screen's bindings say: nothing is rebuilt."""
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        footer = app.screen.query_one(KeyFooter)
        await pilot.press("v")  # the map's keys join the rest: every key the burst below shows
        await pilot.pause()
        rebuilt = count_rebuilds(monkeypatch)
        for key in "evevdb":  # keys hidden and shown again (e, v), lit and dimmed (d steps, b goes back)
            await pilot.press(key)
            await pilot.pause()
            assert footer_shows(footer) == keys_to_show(app.screen), key
        assert rebuilt == []
        await pilot.press("d")  # Back lit again, in place: a click on it goes back (a dimmed key rings the bell)
        await pilot.pause()
        episode = app.screen.session.episode
        steps = episode.tally.timesteps
        back = next(key for key in footer.query("FooterKey") if key.action == "back" and drawn(key, footer))
        await pilot.click(back)
        await pilot.pause()
        assert episode.tally.timesteps == steps - 1


async def test_the_footer_starts_with_help_and_quit(isolated_saves):
    # The drive screen's footer, cut short at 120 columns, ended before its ? and q.
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves))
    async with app.run_test(size=(80, 24)) as pilot:
        footer = app.screen.query_one(KeyFooter)
        await wait_for(pilot, lambda: footer_shows(footer), "the footer's keys")
        assert [action for action, _ in footer_shows(footer)[:2]] == ["help", "quit"]
        assert all(key.region.right <= footer.region.right for key in footer.query("FooterKey")[:2])


async def test_a_footer_told_to_wait_shows_the_keys_it_holds_and_rebuilds_for_new_ones_later(isolated_saves,
                                                                                             monkeypatch):
    # A student's tab: sixty footers rebuilt in the moment of a turn doubled what it cost each tab.
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        footer = app.screen.query_one(KeyFooter)
        await wait_for(pilot, lambda: list(footer.children), "the footer's keys")
        footer.rebuild_after = 0.5
        rebuilt = count_rebuilds(monkeypatch)
        await pilot.press("v")  # the map's keys, which the footer has never held
        await pilot.pause()
        shown, wanted = footer_shows(footer), keys_to_show(app.screen)
        assert rebuilt == [] and "map_passenger" in dict(wanted) and "map_passenger" not in dict(shown)
        assert shown == [key for key in wanted if key in shown] and ("help", True) in shown  # the rest, in order
        await wait_for(pilot, lambda: footer_shows(footer) == keys_to_show(app.screen), "the new keys")
        assert len(rebuilt) <= 1  # rebuilt, or the new keys added in place


async def test_a_key_the_footer_never_held_is_added_in_its_place_not_by_a_rebuild(monkeypatch):
    # A lesson's page with two keys of its own rebuilt all twenty (mounted and styled again).
    from textual.app import App
    from textual.binding import Binding
    from textual.screen import Screen

    class Keys(Screen):
        BINDINGS = [Binding("a", "one", "One"), Binding("b", "two", "Two"), Binding("c", "three", "Three")]
        two = False

        def compose(self):
            yield KeyFooter(compact=True, show_command_palette=False)

        def check_action(self, action, parameters):
            return self.two or action != "two"

    app = App()
    async with app.run_test(size=(80, 10)) as pilot:
        screen = Keys()
        await app.push_screen(screen)
        footer = screen.query_one(KeyFooter)
        await wait_for(pilot, lambda: footer.query("FooterKey"), "the footer's keys")
        assert [action for action, _ in footer_shows(footer)] == ["one", "three"]
        rebuilt = count_rebuilds(monkeypatch)
        kept = set(footer.query("FooterKey"))
        screen.two = True
        screen.refresh_bindings()
        await wait_for(pilot, lambda: len(footer_shows(footer)) == 3, "the new key")
        assert footer_shows(footer) == keys_to_show(screen) and [a for a, _ in footer_shows(footer)] == ["one", "two", "three"]
        assert rebuilt == [] and kept < set(footer.query("FooterKey"))
