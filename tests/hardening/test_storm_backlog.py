"""Keys typed as the app starts all count; a terminal's burst is judged where its keys wait."""

from __future__ import annotations

import gc
import time

from textual import events
from textual.drivers.headless_driver import HeadlessDriver

from taxi_tui.app import TaxiApp
from taxi_tui.key_filter import noting_keys
from taxi_tui.settings import PlaySettings
from tests.helpers import SIZE, wait_for


class StartingApp(TaxiApp):
    def get_default_screen(self):
        self.composing_at = time.monotonic()  # after the app's load, before the first frame
        return super().get_default_screen()


async def test_keys_typed_before_the_first_frame_count_and_a_burst_is_judged_when_its_bindings_run(isolated_saves):
    """Keys typed as the app starts wait through the first screen's composing and first frame, the
    next behind: all but the last were dropped as a storm's (a later screen's opening kept them).

    And the app's first look at a key only forwards it to the focused widget; the key comes back to
    the app for its binding, behind every key of a burst. A 560-key burst passed the first look
    fresh, waited its turn there for seconds, and was never dropped (only the first look was judged).
    """
    app = StartingApp(PlaySettings(saves=isolated_saves, max_steps=0))
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.screen.session.opened, "the drive screen's env")
        assert gc.isenabled()  # paused for the start only (see taxi_tui.start_up)
        episode = app.screen.session.episode
        app.key_filter.stale_seconds = 0.005  # however fast the machine, a start takes longer
        for i in range(5):
            early = events.Key("left" if i % 2 else "right", None)
            early.time = app.composing_at + i * 1e-6
            app.post_message(early)
        await wait_for(pilot, lambda: episode.tally.timesteps == 5, "five steps")
        assert app.dropped_keys == 0

        app.key_filter.stale_seconds = 0.5
        waited = [0.0]
        app.key_filter.clock = lambda: time.monotonic() + waited[0]

        def slow_handling(message) -> None:
            # The first key the focused widget handles takes two seconds (on the filter's clock):
            # every key of the burst behind it waits that long for its binding.
            if isinstance(message, events.Key):
                waited[0] = 2.0

        (app.focused or app.screen).message_signal.subscribe(app.screen, slow_handling, immediate=True)
        terminal = noting_keys(HeadlessDriver, lambda key: app.key_filter.posted(key))(app)
        made = time.monotonic()
        for i in range(40):
            key = events.Key("left" if i % 2 else "right", None)
            key.time = made + i * 1e-6  # each newer than the last, however coarse the clock
            terminal.process_message(key)
        await wait_for(pilot, lambda: app.dropped_keys >= 39, "the backlog to be dropped")
        await pilot.pause()
        assert episode.tally.timesteps <= 5 + 1  # only the newest moved the taxi
