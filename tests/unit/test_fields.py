"""The forms' text fields map onto configs by the command line's rules (no widgets here)."""

from __future__ import annotations

import numpy as np
import pytest

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.fields import FormError, build_config, build_space, float_list, schedule_spec
from taxi_tui.engine.rl.qlearning import DEFAULT_PRESET, MAX_EPISODES, Curves, preset


def fields_of(config) -> dict[str, str]:
    values = {"episodes": str(config.episodes), "seed": "7", "q-init": f"{config.q_init:g}"}
    for name in ("alpha", "gamma", "epsilon"):
        values[name] = f"{getattr(config, name).start:g}"
        values[f"{name}-decay"] = schedule_spec(getattr(config, name))
    return values


def test_fields_map_onto_a_preset_like_the_cli():
    env = EnvConfig()
    default = preset(DEFAULT_PRESET, env=env)
    values = fields_of(default)
    config = build_config(env, DEFAULT_PRESET, values)
    assert config.preset == DEFAULT_PRESET and config.seed == 7 and config.epsilon == default.epsilon
    assert build_config(env, DEFAULT_PRESET, {**values, "alpha": "0.5"}).preset is None
    changed = build_config(env, DEFAULT_PRESET, {**values, "alpha-decay": "exp:0.99:0.1"})
    assert schedule_spec(changed.alpha) == "exp:0.99:0.1"


@pytest.mark.parametrize("field, value", [("episodes", "x"), ("alpha", "2"), ("epsilon-decay", "cosine"),
                                          ("episodes", str(MAX_EPISODES + 1))])
def test_bad_fields_are_form_errors(field, value):
    values = fields_of(preset(DEFAULT_PRESET))
    with pytest.raises(FormError):
        build_config(EnvConfig(), DEFAULT_PRESET, {**values, field: value})


def test_search_fields_make_a_space_checked_before_it_runs():
    values = {"s-alpha": "0.5,1", "s-gamma": "0.9", "s-epsilon": "0.1", "s-epsilon-decay": "constant,linear:0",
              "s-q-init": "0", "s-episodes": "300", "s-seeds": "2", "s-workers": ""}
    space, workers = build_space(EnvConfig(), values)
    assert len(space.configs()) == 4 and space.seeds == 2 and workers is None
    assert float_list("alpha", "0.1, 0.5,1") == (0.1, 0.5, 1.0)
    with pytest.raises(TaxiTuiError, match="alpha: expected comma-separated numbers"):
        build_space(EnvConfig(), {**values, "s-alpha": "0.1,x"})
    with pytest.raises(TaxiTuiError, match="runs"):
        build_space(EnvConfig(), {**values, "s-seeds": "100000000000"})


def test_long_curves_are_binned_into_means_of_consecutive_episodes():
    curves = Curves(np.arange(10.0), np.arange(10), np.zeros(10))
    binned = curves.binned(4)
    assert binned.per_point == 3 and list(binned.returns) == [1.0, 4.0, 7.0, 9.0]
    assert curves.binned(10) is curves
