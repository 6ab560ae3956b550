"""Text from a file, a file name or an argument is shown as text: markup is not parsed (no action
runs on a click, a lone ``[/]`` crashes nothing), and control characters reach neither the terminal
nor stderr. Each hostile string goes into every field a sender controls; where an app is started
to show them, several go in together (joined as a field holds them), so each screen opens once
for a few strings rather than once for each."""

from __future__ import annotations

import os

import pytest
from hostile import HOSTILE, no_control, one_line_error, packed, run_cli, write_replay, write_table
from helpers import wait_for

from taxi_tui.app import TaxiApp
from taxi_tui.engine.errors import printable
from taxi_tui.screens.open_dialog import OpenDialog
from taxi_tui.screens.replay_viewer import ReplayViewer
from taxi_tui.screens.table_info import TableInfo
from taxi_tui.settings import PlaySettings

SIZE = (120, 40)
NAMES = list(HOSTILE)
#: Every hostile string, joined into texts that a file's fields hold (64 characters).
PACKED = packed(NAMES)
#: The strings a run's preset is tried with.
PRESETS = packed(["retitle", "clear", "c1-csi", "click", "close-tag"])


def showing(app, kind) -> bool:
    """Whether the app shows a screen of ``kind``, composed and mounted."""
    return isinstance(app.screen, kind) and app.screen.is_mounted


def file_safe(text: str) -> str:
    return text.replace("/", "_")


def screen_text(app) -> str:
    """Everything the screen draws, as the SVG screenshot has it (what a terminal would be sent)."""
    return app.export_screenshot()


async def app_survives(app, pilot) -> None:
    """The app is running and still answers: the help opens and closes."""
    await pilot.press("question_mark")
    await pilot.pause()
    await pilot.press("escape")
    await pilot.pause()
    assert app.is_running and app._exception is None


@pytest.mark.parametrize("name", NAMES)
def test_printable_leaves_no_control_character(name):
    shown = printable(HOSTILE[name])
    assert no_control(shown) and "\n" not in shown


async def test_a_replays_fields_and_file_name_are_shown_as_text(tmp_path, good_replay_json):
    # Every packed text in one saves folder: the open dialog lists them all at once, and one app
    # opens each in the viewer in turn.
    saves = tmp_path / "saves"
    saves.mkdir()
    paths = {}
    for name, payload in PACKED.items():
        data = {**good_replay_json, "taxi_tui_version": payload[:64], "created": payload[:64]}
        paths[name] = write_replay(saves / f"replay-{file_safe(payload)}.json", data)
    app = TaxiApp(PlaySettings(saves=saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("o")
        await wait_for(pilot, lambda: showing(app, OpenDialog) and app.screen.listed, "the open dialog, listed")
        await pilot.pause()
        assert no_control(screen_text(app))
        await pilot.press("escape")
        for name, path in paths.items():
            app.open_path(path)
            await wait_for(pilot, lambda path=path: showing(app, ReplayViewer) and app.screen.replay.path == path, name)
            about = str(app.screen.query_one("#about").content)
            assert printable(PACKED[name][:64]) in about, name  # shown as written, escaped where it must be
            assert no_control(screen_text(app)), name
            await app_survives(app, pilot)
            await pilot.press("escape")
            await wait_for(pilot, lambda: not isinstance(app.screen, ReplayViewer), "the drive screen")
    assert not os.path.exists("/tmp/x.svg") or "CLICKME" not in open("/tmp/x.svg", errors="replace").read()


async def test_a_tables_meta_and_file_name_are_shown_as_text(tmp_path, good_table):
    # Every packed text in a table of one saves folder: the app starts with the first, the others
    # are opened in turn, and each is shown on every screen that names it.
    from taxi_tui.engine.files.storage import QTABLE_VERSION, load_qtable

    saves = tmp_path / "saves"
    saves.mkdir()
    paths = {}
    for name, payload in PACKED.items():
        meta = {**good_table.meta.to_json(), "format": "taxi-tui-qtable", "format_version": QTABLE_VERSION,
                "created": payload[:64], "taxi_tui_version": payload[:64]}
        paths[name] = write_table(saves / f"qtable-{file_safe(payload)}.npz", good_table.q, meta)
    first = next(iter(paths.values()))
    app = TaxiApp(PlaySettings(saves=saves, qtable=load_qtable(first), driver="q"))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("o")
        await wait_for(pilot, lambda: showing(app, OpenDialog) and app.screen.listed, "the open dialog, listed")
        assert no_control(screen_text(app))
        await pilot.press("escape")
        for name, path in paths.items():
            if path != first:
                app.open_path(path)
            await wait_for(pilot, lambda path=path: app.screen.session.qtable.path == path, name)
            assert no_control(screen_text(app)), name
            await pilot.press("i")
            await wait_for(pilot, lambda: showing(app, TableInfo), "the table's information")
            assert no_control(screen_text(app)), name
            await pilot.press("escape")
            for key in ("z", "c", "g"):  # the quiz, the comparison and the curves name the table too
                await pilot.press(key)
                await pilot.pause(0.2)
                assert no_control(screen_text(app)), (name, key)
                await pilot.press("escape")
                await pilot.pause()
        await app_survives(app, pilot)


async def test_a_saves_folder_with_markup_and_escapes_in_its_path(tmp_path, good_replay_json):
    # The slashes of the closing tags make folders within folders: a path a user could have.
    saves = tmp_path / f"saves {HOSTILE['close-tag']} {HOSTILE['bold']} {HOSTILE['retitle']}"
    saves.mkdir(parents=True)
    write_replay(saves / "replay-a.json", good_replay_json)
    app = TaxiApp(PlaySettings(saves=saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("o")
        await wait_for(pilot, lambda: showing(app, OpenDialog) and app.screen.listed, "the open dialog, listed")
        title = str(app.screen.query_one("#dialog-title").content)
        assert "[/]" in title and "[b]bold[/b]" in title and "\x1b" not in title
        await app_survives(app, pilot)


async def test_notifications_are_text_even_when_a_screen_asks_for_markup(isolated_saves):
    app = TaxiApp(PlaySettings(saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        for payload in HOSTILE.values():
            app.screen.notify(f"file {payload}", title=payload)  # Widget.notify passes markup=True
        await pilot.pause()
        shown = list(app._notifications)
        assert shown and all(not n.markup for n in shown)
        assert all(no_control(n.message) and no_control(n.title) for n in shown)
        assert any("[@click=" in n.message for n in shown)
        await app_survives(app, pilot)


#: Commands that quote what they were given in their error: (arguments, given a hostile text and a folder).
QUOTING = {
    "replay": lambda p, d: ["replay", d / f"{file_safe(p)}.json"],
    "env": lambda p, d: ["eval", "--env", p],
    "qtable": lambda p, d: ["eval", "--qtable", d / f"{file_safe(p)}.npz"],
    "pages": lambda p, d: ["lesson", "--pages", d / file_safe(p)],
    "env-arg": lambda p, d: ["train", "--episodes", "10", "--env-arg", f"{file_safe(p)}=1"],
    "curves": lambda p, d: ["curves", d / f"{file_safe(p)}.npz"],
}


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("command", list(QUOTING))
def test_cli_errors_quote_what_they_were_given_escaped(capsys, tmp_path, name, command):
    args = QUOTING[command](HOSTILE[name], tmp_path)
    code, _, err = run_cli(capsys, *args, "--saves", tmp_path / "saves")
    assert one_line_error(code, err), err


@pytest.mark.parametrize("name", list(PRESETS))
async def test_a_runs_preset_is_text_in_the_curves_list_and_legend(tmp_path, name):
    """The curves screen names runs by their preset, a string from the file."""
    from dataclasses import replace

    from taxi_tui.engine.rl.qlearning import preset
    from taxi_tui.engine.training import train_and_save
    from taxi_tui.screens.curves import CurvesScreen

    saves = tmp_path / "saves"
    saves.mkdir()
    train_and_save(replace(preset("tutorial", episodes=300, seed=0), preset=PRESETS[name]), saves,
                   trainer="step", eval_episodes=2)
    app = TaxiApp(PlaySettings(saves=saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("g")
        await wait_for(pilot, lambda: showing(app, CurvesScreen), "the curves screen")
        await pilot.pause(0.3)
        assert no_control(screen_text(app))
        await app_survives(app, pilot)
