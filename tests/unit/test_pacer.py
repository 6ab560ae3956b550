"""Playback pacing: the steps due at a speed, catching up late ticks, dropping a backlog."""

from __future__ import annotations

from taxi_tui.engine.pacer import (CLASS_MIN_TICKS, CLASS_PLAY_CORES, SERVED_TICKS_PER_SECOND, SPEEDS, TICK_SECONDS,
                                   Pacer, class_ticks_per_second, faster, slower)


def test_pacer_keeps_the_rate_and_catches_up_a_late_tick():
    pacer = Pacer(60, now=0.0, ticks_per_second=60)
    taken = 0
    for tick in range(1, 61):
        due = pacer.due(tick / 60 + 1e-9)
        pacer.took(due)
        taken += due
    assert taken == 60
    late = pacer.due(1.0 + 3 / 60 + 1e-9)  # a tick three intervals late takes three steps
    assert late == 3 and pacer.dropped == 0


def test_pacer_drops_a_backlog_instead_of_queueing_it():
    pacer = Pacer(60, now=0.0, ticks_per_second=60)
    assert pacer.due(2.0) == pacer.burst == 4  # two seconds frozen: 120 due, 4 taken
    assert pacer.dropped == 116
    pacer.took(4)
    assert pacer.due(2.0 + 1 / 60 + 1e-9) == 1  # then on time again


def test_pacer_above_sixty_steps_takes_several_per_tick():
    pacer = Pacer(600, now=0.0, ticks_per_second=60)
    assert pacer.nominal == 10
    assert pacer.due(1 / 60 + 1e-9) == 10


def test_speed_ladder_steps_and_stops_at_its_ends():
    assert faster(5) == 10 and slower(5) == 3
    assert faster(SPEEDS[-1]) == SPEEDS[-1] and slower(SPEEDS[0]) == SPEEDS[0]
    assert faster(7) == 10 and slower(7) == 5  # a speed between two rungs goes to the next one


def test_a_class_of_students_shares_its_playing_ticks_and_never_stops():
    # Sixty tabs at the served rate wanted ten cores of two, and the next page reached them in 11 s.
    assert class_ticks_per_second(1) == class_ticks_per_second(0) == SERVED_TICKS_PER_SECOND
    rates = [class_ticks_per_second(n) for n in (3, 10, 30, 60, 200)]
    assert rates == sorted(rates, reverse=True) and rates[-1] == CLASS_MIN_TICKS
    for students in (5, 10, 20):  # above the floor of a tick a second
        assert students * class_ticks_per_second(students) * TICK_SECONDS <= CLASS_PLAY_CORES + 1e-9
