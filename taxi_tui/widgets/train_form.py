"""The Train tab's form: a preset, the hyperparameters and their schedules, the seed, the trainer and the algorithm.

The fields are parsed by :mod:`taxi_tui.engine.fields`, the same rules ``taxi-tui train`` uses.
"""

from __future__ import annotations

from dataclasses import replace

from textual import on
from textual.app import ComposeResult
from textual.containers import Grid, Vertical
from textual.validation import Integer, Number, ValidationResult, Validator
from textual.widgets import Input, Label, Select, Static

from taxi_tui.engine.rl.algorithms import PLANNERS
from taxi_tui.engine.rl.envs import MAX_USER_SEED, EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.fields import (
    ALGORITHM_CHOICES, CUSTOM, LABELS, SCHEDULE_HELP, FormError, build_config, rewards_field, schedule_spec,
)
from taxi_tui.engine.rl.rewards import RewardError, reward_text
from taxi_tui.engine.rl.qlearning import MAX_ENV_STEPS, MAX_EPISODES, PRESETS, TrainConfig, preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.training import TRAINERS
from taxi_tui.widgets.ordered_input import OrderedInput


class ScheduleSpec(Validator):
    """A schedule spec that :meth:`Schedule.parse` accepts, its end value within [0, 1]."""

    def validate(self, value: str) -> ValidationResult:
        try:
            schedule = Schedule.parse(0.5, value.strip() or "constant")
        except TaxiTuiError as exc:
            return self.failure(str(exc))
        if not 0.0 <= schedule.end <= 1.0:
            return self.failure(f"the end value must be within [0, 1], got {schedule.end:g}")
        return self.success()


class RewardsSpec(Validator):
    """Rewards by name (``step=0 delivery=20``) that the env has, as ``--reward`` takes them."""

    def __init__(self, family: str) -> None:
        super().__init__()
        self.family = family

    def validate(self, value: str) -> ValidationResult:
        try:
            rewards_field(self.family, value)
        except RewardError as exc:
            return self.failure(str(exc))
        return self.success()


class TrainForm(Vertical):
    """The fields of a training run; :meth:`fill` sets them, :meth:`read` turns them into a config."""

    def __init__(self, env: EnvConfig, config: TrainConfig, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.env = env
        self._initial = config

    def compose(self) -> ComposeResult:
        unit = [Number(minimum=0.0, maximum=1.0)]
        with Grid(id="form-grid"):
            yield Label("Preset")
            yield Select([(name, name) for name in (*PRESETS, CUSTOM)], allow_blank=False,
                         value=self._initial.preset or CUSTOM, id="preset")
            yield Label("Trainer")
            yield Select([(name, name) for name in TRAINERS], allow_blank=False, value="auto", id="trainer")
            yield Label("Episodes")
            yield OrderedInput(type="integer", validators=[Integer(minimum=1, maximum=MAX_EPISODES)], id="episodes")
            yield Label("Seed")
            yield OrderedInput(type="integer", placeholder="random", valid_empty=True,
                        validators=[Integer(minimum=0, maximum=MAX_USER_SEED)], id="seed")
            for name in ("alpha", "gamma", "epsilon"):
                yield Label(name)
                yield OrderedInput(validators=unit, id=name)
                yield Label("schedule")
                yield OrderedInput(validators=[ScheduleSpec()], valid_empty=True, placeholder="constant",
                            id=f"{name}-decay")
            yield Label("Initial Q")
            yield OrderedInput(validators=[Number()], id="q-init")
            yield Label("Algorithm")
            yield Select(ALGORITHM_CHOICES, allow_blank=False, value=self._initial.algorithm, id="algorithm")
            yield Label("Rewards")
            yield OrderedInput(validators=[RewardsSpec(self.env.family)], valid_empty=True, id="rewards",
                        placeholder="NAME=VALUE ...")
            yield Label("Env steps")
            yield OrderedInput(type="integer", placeholder="no limit", valid_empty=True,
                        validators=[Integer(minimum=1, maximum=MAX_ENV_STEPS)], id="env-steps")
        yield Static("", id="form-problem", markup=False)
        yield Static(f"Schedules: {SCHEDULE_HELP}, per episode.", id="form-hint")

    def on_mount(self) -> None:
        self.fill(self._initial)

    def fill(self, config: TrainConfig, preset_name: str | None = None) -> None:
        """Show ``config``'s values (the seed only when it has one); the preset shows ``preset_name``."""
        values = {"episodes": str(config.episodes), "q-init": f"{config.q_init:g}",
                  "env-steps": "" if config.env_steps is None else str(config.env_steps),
                  "rewards": reward_text(config.env.family, config.env.rewards)}
        for name in ("alpha", "gamma", "epsilon"):
            sched: Schedule = getattr(config, name)
            values[name] = f"{sched.start:g}"
            values[f"{name}-decay"] = schedule_spec(sched)
        if config.seed is not None:
            values["seed"] = str(config.seed)
        for field, value in values.items():
            self.query_one(f"#{field}", Input).value = value
        name = preset_name or config.preset or CUSTOM
        with self.prevent(Select.Changed):
            self.query_one("#preset", Select).value = name
            self.query_one("#algorithm", Select).value = config.algorithm
        self.show_problems()

    @property
    def trainer(self) -> str:
        return str(self.query_one("#trainer", Select).value)

    def values(self) -> dict[str, str]:
        values = {field: self.query_one(f"#{field}", Input).value for field in LABELS}
        return {**values, "algorithm": str(self.query_one("#algorithm", Select).value)}

    def problems(self) -> list[tuple[str, str]]:
        """(field id, message) for each field its validators refuse (marking it invalid)."""
        found = []
        for field, label in LABELS.items():
            field_input = self.query_one(f"#{field}", Input)
            result = field_input.validate(field_input.value)
            if result is not None and not result.is_valid:
                found.append((field, f"{label if label != 'schedule' else field.split('-')[0] + ' schedule'}: "
                                     f"{result.failure_descriptions[0]}"))
        return found

    def show_problems(self, problems: list[tuple[str, str]] | None = None) -> None:
        problems = self.problems() if problems is None else problems
        self.query_one("#form-problem", Static).update("\n".join(message for _, message in problems))

    def read(self) -> TrainConfig:
        """The config the fields describe.

        Raises:
            FormError: with every problem found (they are shown under the form too).
        """
        try:
            problems = self.problems()
            if problems:
                raise FormError(problems)
            preset_name = str(self.query_one("#preset", Select).value)
            return build_config(self.env, preset_name, self.values())
        except FormError as exc:
            self.show_problems(exc.problems)
            field = next((f for f, _ in exc.problems if f), None)
            if field:
                self.query_one(f"#{field}", Input).focus()
            raise

    @on(Input.Changed)
    def _changed(self, event: Input.Changed) -> None:
        self.show_problems()

    @on(Select.Changed, "#preset")
    def _preset_chosen(self, event: Select.Changed) -> None:
        if event.value in PRESETS:
            seed = self.query_one("#seed", Input).value
            # A preset names hyperparameters: the algorithm chosen stays, unless the preset is a
            # planner's (its hyperparameters are what planning needs).
            algorithm = str(self.query_one("#algorithm", Select).value)
            base = preset(str(event.value), env=self.env)
            self.fill(base if base.algorithm in PLANNERS else replace(base, algorithm=algorithm))
            self.query_one("#seed", Input).value = seed
