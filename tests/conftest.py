"""Shared test set-up: every test gets its own saves folder, so none touches ./saves."""

import pytest


@pytest.fixture(autouse=True)
def isolated_saves(tmp_path, monkeypatch):
    folder = tmp_path / "saves"
    monkeypatch.setenv("TAXI_TUI_SAVES", str(folder))
    return folder
