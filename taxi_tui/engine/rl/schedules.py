"""Per-episode schedules for alpha, epsilon and gamma, as the tutorial's closing section asks."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.files.schema import Fields, Int, Maybe, Num, SchemaError, Spec, Str

KINDS = ("constant", "linear", "exp")


@dataclass(frozen=True)
class Schedule:
    """A value per episode.

    * ``constant``: ``start`` every episode.
    * ``linear``: from ``start`` to ``end`` over ``over`` episodes (all of them when None), then ``end``.
    * ``exp``: ``start * rate**episode`` (``rate`` in (0, 1]), never below ``end`` (the floor).
    """

    start: float
    kind: str = "constant"
    end: float = 0.0
    rate: float = 1.0
    over: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise TaxiTuiError(f"unknown schedule {self.kind!r} (use one of {', '.join(KINDS)})")
        if self.kind == "exp" and not 0 < self.rate <= 1:
            raise TaxiTuiError(f"exp schedule rate must be in (0, 1], got {self.rate}")
        if self.over is not None and self.over < 1:
            raise TaxiTuiError(f"linear schedule length must be >= 1, got {self.over}")

    def values(self, episodes: int) -> np.ndarray:
        """The value for each of ``episodes`` episodes, as float64."""
        ep = np.arange(episodes, dtype=np.float64)
        if self.kind == "constant":
            return np.full(episodes, float(self.start))
        if self.kind == "linear":
            # Over N episodes: the first is ``start``, the N-th is ``end`` (so ``over`` equal to the
            # run's length is the same schedule as no ``over`` at all).
            span = float(max((self.over or episodes) - 1, 1))
            frac = np.minimum(ep / span, 1.0)
            return self.start + (self.end - self.start) * frac
        # rate <= 1, so the values fall: the floor holds from the first episode it is reached.
        return np.maximum(self.start * self.rate**ep, self.end)

    def describe(self) -> str:
        if self.kind == "constant":
            return f"{self.start:g}"
        if self.kind == "linear":
            over = f" over {self.over} episodes" if self.over else ""
            return f"{self.start:g} -> {self.end:g} linear{over}"
        return f"{self.start:g} x {self.rate:g}/episode, floor {self.end:g}"

    def to_json(self) -> dict[str, Any]:
        return {"start": self.start, "kind": self.kind, "end": self.end, "rate": self.rate, "over": self.over}

    @classmethod
    def from_json(cls, data: Any, where: str = "schedule") -> Schedule:
        """Read a schedule from a file: an object as :meth:`to_json` writes it, or a bare number.

        Raises:
            SchemaError: naming the field that does not fit.
        """
        return SCHEDULE_SPEC.read(data, where)

    @classmethod
    def parse(cls, start: float, spec: str | None) -> Schedule:
        """Build from a start value and a CLI spec.

        ``constant``, ``linear:END[:EPISODES]`` or ``exp:RATE[:FLOOR]``.

        Raises:
            TaxiTuiError: for a spec that does not parse.
        """
        if not spec or spec == "constant":
            return cls(float(start))
        kind, *args = spec.split(":")
        try:
            nums = [float(x) for x in args]
        except ValueError:
            raise TaxiTuiError(f"bad schedule {spec!r}: numbers expected after the kind") from None
        if not all(math.isfinite(x) for x in nums):
            raise TaxiTuiError(f"bad schedule {spec!r}: the numbers must be finite")
        if kind == "linear" and len(nums) == 2 and (nums[1] != int(nums[1]) or nums[1] < 1):
            raise TaxiTuiError(f"bad schedule {spec!r}: the length is a whole number of episodes >= 1")
        if kind == "linear" and 1 <= len(nums) <= 2:
            return cls(float(start), "linear", end=nums[0], over=int(nums[1]) if len(nums) == 2 else None)
        if kind == "exp" and 1 <= len(nums) <= 2:
            return cls(float(start), "exp", rate=nums[0], end=nums[1] if len(nums) == 2 else 0.0)
        raise TaxiTuiError(f"bad schedule {spec!r} (use constant, linear:END[:EPISODES] or exp:RATE[:FLOOR])")


def _build(f: dict[str, Any]) -> Schedule:
    try:
        return Schedule(f["start"], f["kind"], f["end"], f["rate"], f["over"])
    except TaxiTuiError as exc:
        raise SchemaError(str(exc)) from None


class _ScheduleSpec(Spec):
    """A schedule object, or a bare number for a constant."""

    fields = Fields(
        required={"start": Num(0, 1)},
        optional={"kind": (Str(20, KINDS), "constant"), "end": (Num(0, 1), 0.0), "rate": (Num(0, 1), 1.0),
                  "over": (Maybe(Int(1, 10**9)), None)},
        build=_build,
    )

    def read(self, value: Any, where: str = "schedule") -> Schedule:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return _build({"start": Num(0, 1).read(value, where), "kind": "constant", "end": 0.0, "rate": 1.0,
                           "over": None})
        return self.fields.read(value, where)


SCHEDULE_SPEC = _ScheduleSpec()
