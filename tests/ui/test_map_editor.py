"""The map editor as a teacher uses it: keys and clicks draw the lake, a map that cannot be used is
refused in one line, enter makes the drawn map the env (the Learn screen learns on it, with its optimum)."""

from __future__ import annotations

from helpers import SIZE

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.screens.learn import LearnScreen
from taxi_tui.screens.map_editor import MapEditor
from taxi_tui.settings import LearnSettings
from taxi_tui.widgets.lake_canvas import CELL, LakeCanvas

LAKE = EnvConfig("FrozenLake-v1", {"is_slippery": False})


async def test_a_drawn_map_becomes_the_env(isolated_saves):
    app = TaxiApp(LearnSettings(saves=isolated_saves, config=preset("fast", seed=3, env=LAKE)))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("W")
        editor = app.screen
        assert isinstance(editor, MapEditor) and editor.draft.rows == ("SFFF", "FHFH", "FFFH", "HFFG")
        await pilot.press("e", "minus")  # an empty 3 x 3: S top left, G bottom right ... cut to 3 x 3: no goal
        assert editor.draft.rows == ("SFF", "FFF", "FFF") and "no goal" in str(editor.query_one("#map-check").render())
        await pilot.press("enter")
        assert app.screen is editor  # refused: the editor stays open
        await pilot.press("down", "down", "right", "right", "g", "up", "h")
        await pilot.click(LakeCanvas, offset=(CELL * 1 + 1, 1))  # a click: the next tile (F -> H)
        assert editor.draft.rows == ("SFF", "FHH", "FFG")
        await pilot.press("enter")
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, LearnScreen) and screen is not editor
        drawn = screen.session.config.env
        assert drawn.kwargs == {"is_slippery": False, "desc": ["SFF", "FHH", "FFG"]}
        assert screen.session.config.seed == 3 and screen.session.q.shape == (9, 4)
        assert screen.optimum.mean_return == optimum(drawn).mean_return == 1.0
        await pilot.press("W", "e", "enter")  # drawn again: the screen on it takes this one's place
        await pilot.pause()
        assert len(app.screen_stack) == 2 and app.screen.session.config.env.kwargs["desc"] == ["SFF", "FFF", "FFG"]
