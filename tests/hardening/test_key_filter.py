"""The key-storm filter on its own: on a fake clock, stale keys go, the newest and the ways out stay."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from textual import events

from taxi_tui.key_filter import (
    KEEP_AT_MOST,
    NEVER_DROPPED,
    STALE_KEY_SECONDS,
    STORM_KEYS,
    STORM_STALE_SECONDS,
    KeyStormFilter,
    message_clock,
)

PACKAGE = Path(__file__).resolve().parents[2] / "taxi_tui"


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def key(name: str, at: float) -> events.Key:
    event = events.Key(name, name if len(name) == 1 else None)
    event.time = at
    return event


def test_a_key_that_waited_too_long_with_newer_ones_behind_is_dropped():
    clock = FakeClock()
    keys = KeyStormFilter(clock)
    old, new = key("right", 100.0), key("left", 100.2)
    keys.posted(old)
    keys.posted(new)
    clock.now = 100.0 + STALE_KEY_SECONDS + 0.01
    assert keys.drops(old) and keys.dropped == 1
    assert not keys.drops(new)  # the newest is served, however late
    assert keys.dropped == 1


def test_a_key_served_in_time_is_kept():
    clock = FakeClock()
    keys = KeyStormFilter(clock)
    first, second = key("right", 100.0), key("left", 100.1)
    keys.posted(first)
    keys.posted(second)
    clock.now = 100.0 + STALE_KEY_SECONDS - 0.01
    assert not keys.drops(first)
    assert keys.dropped == 0


@pytest.mark.parametrize("name", sorted(NEVER_DROPPED))
def test_the_ways_out_are_never_dropped_however_late(name):
    clock = FakeClock()
    keys = KeyStormFilter(clock)
    late = key(name, 100.0)
    keys.posted(late)
    keys.posted(key("right", 104.0))
    clock.now = 105.0
    assert not keys.drops(late)


def test_the_filter_reads_the_clock_that_stamps_textual_s_keys():
    clock = message_clock()
    assert clock in (time.monotonic, time.perf_counter)
    before = clock()
    stamped = events.Key("right", None).time
    assert before <= stamped <= clock()


def test_without_a_clock_nothing_is_dropped():
    keys = KeyStormFilter()
    keys.clock = None
    stale = key("right", 0.0)
    keys.posted(stale)
    keys.posted(key("left", 50.0))
    assert not keys.drops(stale)


def test_no_module_imports_textual_s_private_modules():
    for path in PACKAGE.rglob("*.py"):
        for line in path.read_text().splitlines():
            stripped = line.strip()
            assert not stripped.startswith(("from textual._", "import textual._")), f"{path}: {stripped}"


def test_keys_made_while_the_app_made_its_env_are_kept_however_late():
    """The drive screen makes its env after the first frame: a key pressed as the board appeared
    waited through it, with the next key behind, and was dropped as a storm's (a served tab lost it)."""
    clock = FakeClock()
    clock.now = 100.0
    keys = KeyStormFilter(clock)
    with keys.keeping():
        early, next_one = key("down", 100.1), key("up", 100.4)
        keys.posted(early)
        keys.posted(next_one)
        clock.now = 101.5  # the env took over a second to make
    assert not keys.drops(early) and keys.dropped == 0
    later, behind = key("down", 102.0), key("up", 102.1)
    keys.posted(later)
    keys.posted(behind)
    clock.now = 102.0 + STALE_KEY_SECONDS + 0.01
    assert keys.drops(later)  # after it, a stale key with newer ones behind is a storm's again


def test_keys_are_kept_from_a_screen_s_request_until_it_is_drawn_and_never_for_long():
    """A screen that opens slowly holds the queue: the keys pressed since it was asked for are kept
    until its first frame; one that never draws does not switch the filter off for good."""
    clock = FakeClock()
    keys = KeyStormFilter(clock)
    drawn = keys.hold(since=99.5)  # the request was made half a second ago
    made, behind = key("n", 99.8), key("n", 100.5)
    keys.posted(made)
    keys.posted(behind)
    clock.now = 102.0
    drawn()
    assert not keys.drops(made) and not keys.drops(behind)
    after, newer = key("n", 102.1), key("n", 102.2)
    keys.posted(after)
    keys.posted(newer)
    clock.now = 103.0
    assert keys.drops(after)  # made after the first frame: a storm's again

    keys.hold()  # never released
    late, later = key("n", 103.0 + KEEP_AT_MOST + 1), key("n", 103.0 + KEEP_AT_MOST + 2)
    keys.posted(late)
    keys.posted(later)
    clock.now = later.time + 1
    assert keys.drops(late)


def test_in_a_storm_a_key_waits_less_before_it_goes_and_typing_keeps_the_longer_wait():
    clock = FakeClock()
    typed, stormed = KeyStormFilter(clock), KeyStormFilter(clock)
    typing = [key("right", 100.0 + n / 20) for n in range(STORM_KEYS)]  # 20 a second: a held key
    storm = [key("right", 100.0 + n / 1000) for n in range(STORM_KEYS)]  # a paste
    for keys, made in ((typed, typing), (stormed, storm)):
        for k in made:
            keys.posted(k)
    assert stormed.storming() and not typed.storming()
    clock.now = 100.0 + STORM_STALE_SECONDS + 0.01
    assert stormed.drops(storm[0])
    assert not typed.drops(typing[0])  # waited less than STALE_KEY_SECONDS
    clock.now = 100.0 + STALE_KEY_SECONDS + 0.01
    assert typed.drops(typing[0])
