"""Every text field of the app acts on its keys in the order they were typed, however many wait (a
served tab's keys queue while its app is busy: Textual issue #6605, met first in the class's name
dialog, see test_class_joining.py): the Train form's fields, the Learn screen's skip row, the search."""

from __future__ import annotations

import ast
from pathlib import Path

from helpers import SIZE, wait_for
from textual import events
from textual.widgets import Input

import taxi_tui
from taxi_tui.screens.train import TrainScreen
from taxi_tui.widgets.ordered_input import OrderedInput

#: "Clear the field, type 250, tab on", as a browser sends it.
KEYS = [("end", None), *[("backspace", None)] * 8, ("2", "2"), ("5", "5"), ("0", "0"), ("tab", "\t")]


async def test_a_burst_typed_into_the_train_form_is_kept_as_typed(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+t")
        await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen), "the Train screen")
        field = app.screen.query_one("#episodes", Input)
        field.focus()
        await pilot.pause()
        for key, character in KEYS:  # each posted before the one before is handled
            app.post_message(events.Key(key, character))
        await wait_for(pilot, lambda: app.focused is not field, "the tab to the next field")
        assert field.value == "250"


def test_no_field_is_a_plain_input():
    package = Path(taxi_tui.__file__).parent
    plain = []
    for path in package.rglob("*.py"):
        source = path.read_text(encoding="utf-8")
        if "Input(" not in source:
            continue
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Input":
                plain.append(f"{path.relative_to(package)}:{node.lineno}")
    assert not plain, f"use {OrderedInput.__name__}: {plain}"
