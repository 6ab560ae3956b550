"""The lesson's pages as files (a teacher's own folder too, broken ones refused in one line), the
engine object behind each page's board, and what the lesson computes when it opens."""

from __future__ import annotations

import os

import numpy as np
import pytest

from taxi_tui.engine.teaching.comparison import compare
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.teaching.lesson import (
    LIVE_KINDS, MAX_PAGE_BYTES, LessonError, Materials, compare_elsewhere, load_pages, page_session, prepare,
    text_too_big,
)
from taxi_tui.engine.session import DriveSession

PAGE = "---\ntitle: {title}\nlive: {live}\n{extra}---\nSome *Markdown*.\n"


def write(folder, name: str, text: str):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(text, encoding="utf-8")


def test_the_packages_lesson_tells_the_tutorials_story_in_order():
    pages = load_pages()
    assert len(pages) == 11
    assert pages[0].title == "The problem" and pages[1].state == 328
    assert {p.live for p in pages} == set(LIVE_KINDS)
    assert all(p.text and len(p.title) <= 80 for p in pages)
    text = " ".join(p.text for p in pages)
    for fact in ("state 328", "1,117 steps with 363 penalties", "7.93", "13.07", "Taxi-v4", "FrozenLake"):
        assert fact in text, fact


def test_a_teachers_folder_is_read_in_file_name_order(tmp_path):
    folder = tmp_path / "mine"
    write(folder, "02-second.md", PAGE.format(title="Second", live="learn", extra="speed: 3\n"))
    write(folder, "01-first.md", PAGE.format(title="First", live="drive", extra="state: 328\nenv: Taxi-v4\n"))
    write(folder, "notes.txt", "not a page")
    pages = load_pages(folder)
    assert [p.title for p in pages] == ["First", "Second"]
    assert pages[0].state == 328 and pages[1].speed == 3.0 and pages[1].text == "Some *Markdown*."


@pytest.mark.parametrize("text, problem", [
    ("no header at all", "starts with a header"),
    ("---\ntitle: x\nlive: drive\n", "starts with a header"),
    (PAGE.format(title="", live="drive", extra=""), "no title"),
    (PAGE.format(title="x", live="dance", extra=""), "live: 'dance' is not one of"),
    (PAGE.format(title="x", live="drive", extra="colour: red\n"), "unknown header field(s) colour"),
    (PAGE.format(title="x", live="drive", extra="state: many\n"), "state: 'many' is not a number"),
    (PAGE.format(title="x", live="drive", extra="speed: 5000\n"), "speed: 5000.0 is out of range"),
    (PAGE.format(title="x", live="drive", extra="just words\n"), "is not 'key: value'"),
])
def test_a_broken_page_is_refused_in_one_line_naming_it(tmp_path, text, problem):
    write(tmp_path / "lesson", "03-broken.md", text)
    with pytest.raises(LessonError) as info:
        load_pages(tmp_path / "lesson")
    message = str(info.value)
    assert "03-broken.md" in message and problem in message and "\n" not in message


HEADER = "---\ntitle: T\nlive: drive\n---\n"


@pytest.mark.parametrize("body, problem", [
    ("| " + " | ".join(f"c{i}" for i in range(3000)) + " |\n|" + "-|" * 3000, "3000 columns"),  # 42 KB: 54 s to draw
    ("\n".join(f"# heading {i}" for i in range(4000)), "more than 80 blocks"),  # 6,000 took 33 s
    ("\n\n".join(f"Paragraph {i}." for i in range(1500)), "more than 80 blocks"),  # 10 s
    ("\n".join(f"| {i} | x |" for i in range(50)), "more than 40 rows"),
    # A fence the parser does not take for one (a backtick in its info): 16,000 took 39 s and 1.1 GB.
    ("```a`b\n\n" + "# a\n" * 16_000, "more than 80 blocks"),
    ("> " * 40 + "deep", "nested more than 12 deep"),
], ids=["3000-columns", "headings", "paragraphs", "rows", "not-a-fence", "nested"])
def test_a_page_too_big_to_draw_is_refused_in_one_line(tmp_path, body, problem):
    write(tmp_path, "01-big.md", HEADER + body)
    with pytest.raises(LessonError, match=problem) as caught:
        load_pages(tmp_path)
    assert "01-big.md" in str(caught.value) and "\n" not in str(caught.value)


def test_what_a_page_may_hold_is_drawn():
    fenced = "```\n" + "code\n" * 500 + "```"  # one block, however long
    assert all(text_too_big(text) is None for text in (
        "\n\n".join(f"Paragraph {i}." for i in range(80)),
        "\n".join("| " + " | ".join("x" * 8) + " |" for _ in range(40)),
        fenced,
        *(page.text for page in load_pages()),
    ))


def test_folders_that_are_not_lessons_are_refused(tmp_path):
    with pytest.raises(LessonError, match="not a folder of lesson pages"):
        load_pages(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(LessonError, match="no pages"):
        load_pages(tmp_path / "empty")
    write(tmp_path / "big", "01-big.md", PAGE.format(title="x", live="drive", extra="") + "a" * MAX_PAGE_BYTES)
    with pytest.raises(LessonError, match="01-big.md"):
        load_pages(tmp_path / "big")
    (tmp_path / "binary").mkdir()
    (tmp_path / "binary" / "01-bin.md").write_bytes(b"---\ntitle: \xff\xfe\n---\n")
    with pytest.raises(LessonError, match="not UTF-8"):
        load_pages(tmp_path / "binary")


def test_a_fifo_among_the_pages_is_refused_not_opened(tmp_path):
    folder = tmp_path / "lesson"
    write(folder, "01-fine.md", PAGE.format(title="Fine", live="drive", extra=""))
    os.mkfifo(folder / "02-pipe.md")  # opening it to read would wait for ever
    with pytest.raises(LessonError, match="02-pipe.md: not a regular file"):
        load_pages(folder)


def test_each_page_kind_has_the_engine_object_it_describes(optimal_qtable):
    kinds = {p.live: p for p in load_pages()}
    assert isinstance(page_session(kinds["learn"]), LearnSession)
    assert page_session(kinds["learn"]).config.preset == "tutorial"
    assert page_session(kinds["map"]).config.preset == "fast"
    random = page_session(kinds["random"])
    assert random.driver == "random" and random.max_steps == 0 and random.episode.state == 328
    train = page_session(kinds["train"], optimal_qtable)
    assert train.driver == "q" and train.qtable is optimal_qtable
    optimum = page_session(kinds["optimum"])
    assert optimum.driver == "q" and optimum.q.shape == (500, 6)
    assert isinstance(page_session(kinds["drive"]), DriveSession) and page_session(kinds["drive"]).driver == "human"
    assert page_session(kinds["next"]).config.id == "FrozenLake-v1"
    assert page_session(kinds["compare"]) is None and page_session(kinds["hyper"]) is None


def test_the_comparison_in_its_own_process_is_the_same_as_in_this_one(optimal_qtable):
    config = EnvConfig()
    here = compare(config, optimal_qtable, 4, 7).to_json()
    there = compare_elsewhere(config, optimal_qtable, episodes=4, seed=7)
    for key in ("random_unbounded", "random", "q", "optimum"):
        assert there[key] == here[key], key


def test_prepare_fills_only_what_is_missing_and_stops_when_asked(lesson_materials):
    ready = []
    materials = Materials(table=lesson_materials.table, comparison=lesson_materials.comparison)
    prepare(materials, on_ready=ready.append)
    assert ready == ["hyper"] and [label for label, _ in materials.hyper][0].startswith("alpha 0.1")
    assert all(materials.ready_for(kind) for kind in LIVE_KINDS)
    stopped = Materials()
    prepare(stopped, should_stop=lambda: True)
    assert stopped.table is None and not stopped.ready_for("train") and stopped.ready_for("drive")


def test_the_hyperparameter_runs_show_what_the_page_says(lesson_materials):
    final = {label: run.curves.greedy_returns[-1] for label, run in lesson_materials.hyper}
    slow, fast, decayed = final.values()
    assert slow < fast - 10  # alpha 0.1 is still far off after 3,000 episodes; alpha 1 is near the optimum
    assert np.isclose(decayed, 7.93, atol=0.05)
