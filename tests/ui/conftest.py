"""Fixtures for the Pilot tests (``optimal_qtable`` is in the tests' root conftest)."""

from __future__ import annotations

import pytest

from taxi_tui.app import TaxiApp
from taxi_tui.settings import PlaySettings


@pytest.fixture
def make_app(isolated_saves):
    """Build a TaxiApp for the tests: seed 0, Taxi-v4, an empty saves folder, paused."""

    def build(**changes) -> TaxiApp:
        settings = PlaySettings(**{"seed": 0, "saves": isolated_saves, **changes})
        return TaxiApp(settings)

    return build
