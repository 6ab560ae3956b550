"""Typed reading of JSON data from files: one declarative style for every format taxi-tui reads.

A format is described by :class:`Spec` objects (``Fields``, ``Int``, ``Num`` ...); ``spec.read(data)``
returns the checked value or raises :class:`SchemaError` naming the field (``steps[3].action``) and
what is wrong, in one line. Everything that comes from a file is bounded here: numbers by range,
strings and lists by length, free-form values (env arguments) by depth and size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

from taxi_tui.engine.errors import TaxiTuiError

#: Strings from files are names, dates and versions: longer ones are refused, not shown.
MAX_STR = 4096
#: Free-form values (env arguments): nesting and item counts a hand-written map never needs more of.
MAX_DEPTH, MAX_ITEMS = 4, 4096


class SchemaError(TaxiTuiError, ValueError):
    """A value that does not fit its spec; the message is one line (a project error: wherever one
    escapes, the CLI and the app show it as one)."""


def kind(value: Any) -> str:
    """How a message names the type of ``value``."""
    if value is None:
        return "null"
    names = {bool: "a boolean", int: "a whole number", float: "a number", str: "a string",
             list: "a list", dict: "an object"}
    return names.get(type(value), type(value).__name__)


def short(value: Any, limit: int = 40) -> str:
    """``repr(value)`` cut to ``limit`` characters and free of control characters, for one line."""
    text = repr(value)
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class Spec:
    """Reads one value; subclasses say what is allowed."""

    def read(self, value: Any, where: str = "the value") -> Any:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class Int(Spec):
    """A whole number in ``lo..hi`` (booleans are not numbers here, though Python says they are)."""

    lo: int = 0
    hi: int | None = None

    def read(self, value: Any, where: str = "the value") -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SchemaError(f"{where} must be a whole number, got {kind(value)}")
        if value < self.lo or (self.hi is not None and value > self.hi):
            top = "" if self.hi is None else str(self.hi)
            raise SchemaError(f"{where} = {short(value)} is out of range {self.lo}..{top}")
        return value


@dataclass(frozen=True)
class Num(Spec):
    """A finite number (int or float), optionally within ``[lo, hi]``; read as a float."""

    lo: float | None = None
    hi: float | None = None

    def read(self, value: Any, where: str = "the value") -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SchemaError(f"{where} must be a number, got {kind(value)}")
        try:
            number = float(value)
        except OverflowError:
            raise SchemaError(f"{where} is too large to be a number") from None
        if not math.isfinite(number):
            raise SchemaError(f"{where} must be finite, got {value}")
        if (self.lo is not None and number < self.lo) or (self.hi is not None and number > self.hi):
            raise SchemaError(f"{where} = {number:g} is out of range [{self.lo:g}, {self.hi:g}]")
        return number


@dataclass(frozen=True)
class Bool(Spec):
    def read(self, value: Any, where: str = "the value") -> bool:
        if not isinstance(value, bool):
            raise SchemaError(f"{where} must be true or false, got {kind(value)}")
        return value


@dataclass(frozen=True)
class Str(Spec):
    """A string of at most ``max_len`` characters; with ``choices``, one of them."""

    max_len: int = MAX_STR
    choices: tuple[str, ...] | None = None

    def read(self, value: Any, where: str = "the value") -> str:
        if not isinstance(value, str):
            raise SchemaError(f"{where} must be a string, got {kind(value)}")
        if len(value) > self.max_len:
            raise SchemaError(f"{where} is {len(value):,} characters long (at most {self.max_len:,})")
        if self.choices is not None and value not in self.choices:
            raise SchemaError(f"{where} {short(value)} is not one of {', '.join(self.choices)}")
        return value


@dataclass(frozen=True)
class Maybe(Spec):
    """``spec``, or null."""

    spec: Spec

    def read(self, value: Any, where: str = "the value") -> Any:
        return None if value is None else self.spec.read(value, where)


@dataclass(frozen=True)
class ListOf(Spec):
    """A list of ``item`` values, at most ``max_len`` of them."""

    item: Spec
    max_len: int = MAX_ITEMS

    def read(self, value: Any, where: str = "the value") -> list[Any]:
        if not isinstance(value, list):
            raise SchemaError(f"{where} must be a list, got {kind(value)}")
        if len(value) > self.max_len:
            raise SchemaError(f"{where} holds {len(value):,} items (at most {self.max_len:,})")
        return [self.item.read(x, f"{where}[{i}]") for i, x in enumerate(value)]


@dataclass(frozen=True)
class Mapping(Spec):
    """An object whose keys are short strings and whose values are all ``value``."""

    value: Spec
    max_len: int = 256

    def read(self, data: Any, where: str = "the value") -> dict[str, Any]:
        if not isinstance(data, dict):
            raise SchemaError(f"{where} must be an object, got {kind(data)}")
        if len(data) > self.max_len:
            raise SchemaError(f"{where} holds {len(data):,} fields (at most {self.max_len:,})")
        return {Str(200).read(k, f"a key of {where}"): self.value.read(v, f"{where}.{k}") for k, v in data.items()}


@dataclass(frozen=True)
class Free(Spec):
    """Plain JSON values (scalars, lists, objects with string keys), bounded in depth and size."""

    max_depth: int = MAX_DEPTH
    max_items: int = MAX_ITEMS

    def read(self, value: Any, where: str = "the value") -> Any:
        budget = [self.max_items]
        return self._read(value, where, self.max_depth, budget)

    def _read(self, value: Any, where: str, depth: int, budget: list[int]) -> Any:
        budget[0] -= 1
        if budget[0] < 0:
            raise SchemaError(f"{where}: more than {self.max_items:,} values")
        if value is None or isinstance(value, (bool, str)):
            return Str().read(value, where) if isinstance(value, str) else value
        if isinstance(value, (int, float)):
            return value if isinstance(value, int) and abs(value) < 2**63 else Num().read(value, where)
        if depth <= 0 or not isinstance(value, (list, dict)):
            raise SchemaError(f"{where} is nested too deeply" if depth <= 0 else f"{where}: {kind(value)}")
        if isinstance(value, list):
            return [self._read(x, f"{where}[{i}]", depth - 1, budget) for i, x in enumerate(value)]
        return {Str(200).read(k, f"a key of {where}"): self._read(v, f"{where}.{k}", depth - 1, budget)
                for k, v in value.items()}


@dataclass(frozen=True)
class Fields(Spec):
    """An object with ``required`` fields and ``optional`` ones (with their defaults).

    Other fields are ignored (a file may carry more than this version reads). ``build`` turns the
    checked fields (a dict by field name) into the value returned.
    """

    required: dict[str, Spec] = field(default_factory=dict)
    optional: dict[str, tuple[Spec, Any]] = field(default_factory=dict)
    build: Callable[[dict[str, Any]], Any] | None = None

    def read(self, value: Any, where: str = "the value") -> Any:
        if not isinstance(value, dict):
            raise SchemaError(f"{where} must be an object, got {kind(value)}")
        prefix = "" if where in ("the value", "the file's top level") else f"{where}."
        out: dict[str, Any] = {}
        for name, spec in self.required.items():
            if name not in value:
                raise SchemaError(f"missing field '{prefix}{name}'")
            out[name] = spec.read(value[name], f"{prefix}{name}")
        for name, (spec, default) in self.optional.items():
            out[name] = spec.read(value[name], f"{prefix}{name}") if name in value else default
        return self.build(out) if self.build else out
