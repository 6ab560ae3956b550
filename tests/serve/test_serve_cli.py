"""``taxi-tui serve``'s command line: who may join (loopback, the join code), what each session
runs (checked once, at start, with the server's saves folder), and its one-line errors."""

from __future__ import annotations

import argparse
import sys

import pytest

from taxi_tui.__main__ import main
from taxi_tui.classroom.codes import is_code, new_code
from taxi_tui.classroom.hosts import is_loopback
from taxi_tui.classroom.server import ClassroomServer, describe
from taxi_tui.cli.serve import child_argv, default_url, join_code, only_this_machine
from taxi_tui.engine.errors import TaxiTuiError


def run_cli(capsys, *args: str) -> tuple[int, str]:
    try:
        code = main(list(args))
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("host, loopback", [
    ("127.0.0.1", True), ("127.0.0.2", True), ("::1", True), ("localhost", True),
    ("0.0.0.0", False), ("::", False), ("192.168.1.20", False), ("10.0.0.1", False), ("no-such-host.invalid", False),
])
def test_only_loopback_counts_as_this_machine(host, loopback):
    assert is_loopback(host) is loopback


def test_off_loopback_a_code_is_made_and_on_loopback_only_when_asked():
    ask = argparse.Namespace(code=None)
    assert join_code(ask, loopback=True) is None
    made = {join_code(ask, loopback=False) for _ in range(20)}
    assert len(made) == 20 and all(len(code) >= 8 for code in made)  # random, and not short
    assert join_code(argparse.Namespace(code="room-12"), loopback=True) == "room-12"
    for bad in ("abc", "a b c d", "x" * 65, "[b]x[/b]", "\x1b]0;t\x07code"):
        with pytest.raises(TaxiTuiError, match="--code"):
            join_code(argparse.Namespace(code=bad), loopback=True)


def test_the_banner_says_who_may_join_and_what_it_does_not_do():
    open_room = ClassroomServer(["true"], host="0.0.0.0", port=8000, code="room-12",
                                public_url=default_url("0.0.0.0", 8000))
    lines = describe(open_room)
    assert lines[0].startswith("taxi-tui classroom: open http://") and lines[0].endswith(":8000/?code=room-12")
    assert "0.0.0.0" not in lines[0]  # the address students can reach, not the wildcard
    assert any("room-12" in line and "403" in line for line in lines)
    assert any("No TLS" in line and "reverse proxy" in line for line in lines)
    here = describe(ClassroomServer(["true"], host="127.0.0.1", port=8001, code=None,
                                    public_url="http://127.0.0.1:8001"))
    assert here[0] == "taxi-tui classroom: open http://127.0.0.1:8001/"
    assert any("this machine only" in line for line in here)
    assert new_code() != new_code()
    room = ClassroomServer(["true"], host="127.0.0.1", port=8002, code="room-12", teacher_code="lead-34",
                           public_url="http://127.0.0.1:8002")
    assert any("teacher=lead-34" in line for line in describe(room))  # a code made here is said once
    given = describe(room, teacher_code_given=True)  # one the teacher gave is theirs: not in a log
    assert not any("lead-34" in line for line in given) and any("teacher=YOUR-TEACHER-CODE" in line for line in given)


def test_a_code_made_here_reads_off_a_projector_and_can_be_given_back_to_serve():
    # A code that began with "-" (one of the URL-safe characters) was read by serve as an option.
    codes = [new_code() for _ in range(200)]
    assert all(is_code(code) and set(code) <= set("23456789abcdefghijkmnpqrstuvwxyz") for code in codes)
    assert len(set(codes)) == len(codes)


def test_each_session_runs_the_command_with_the_servers_saves_folder(tmp_path):
    argv = child_argv("watch", ["--agent", "q", "--seed", "3"], tmp_path)
    assert argv[:3] == [sys.executable, "-m", "taxi_tui"]
    assert argv[3:] == ["watch", "--agent", "q", "--seed", "3", "--saves", str(tmp_path)]


@pytest.mark.parametrize("args, word", [
    (["--saves", "/tmp/x"], "--saves before the command"),
    (["--saves=/tmp/x"], "--saves before the command"),
    (["--no-such-option"], "does not take"),
    (["--seed", "banana"], "does not take"),
])
def test_options_a_session_cannot_take_are_refused_at_start(tmp_path, args, word):
    with pytest.raises(TaxiTuiError, match=word):
        child_argv("play", args, tmp_path)


@pytest.mark.parametrize("args, word", [
    (["serve", "--code", "no"], "--code"),
    (["serve", "--port", "70000"], "port"),
    (["serve", "play", "--speed", "nan"], "does not take"),
    (["serve", "replay"], "invalid choice"),
    (["serve", "play", "--saves", "x"], "--saves before"),
])
def test_serve_errors_are_one_line_and_exit_2(capsys, tmp_path, args, word):
    code, err = run_cli(capsys, *args)
    assert code == 2 and word in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_without_textual_serve_it_says_how_to_get_it(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "taxi_tui.classroom.server", None)  # as if textual-serve were missing
    code, err = run_cli(capsys, "serve", "--port", "8123")
    assert code == 2 and "pip install 'taxi-tui[serve]'" in err and len(err.strip().splitlines()) == 1


def test_a_port_in_use_is_one_line(capsys, tmp_path):
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        code, err = run_cli(capsys, "serve", "--port", str(port), "--saves", str(tmp_path))
    assert code == 2 and f"cannot serve on 127.0.0.1:{port}" in err and len(err.strip().splitlines()) == 1


def test_the_load_benchmark_answers_every_key_and_leaves_nothing(tmp_path):
    from taxi_tui.cli.bench_serve import format_serve, measure_serve

    data = measure_serve(sessions=(2,), rounds=2)
    (run,) = data["runs"]
    assert run["app_processes"] == 2 and run["never_drawn"] == 0
    assert run["keys"] == 2 * (2 + 1) and run["keys_unanswered"] == 0  # two rounds together, one at own pace
    assert run["processes_left_after_close"] == 0 and run["rss_per_session_mb"] > 10
    assert any(line.split()[0] == "2" for line in format_serve(data)[2:])


@pytest.mark.parametrize("given, meant", [
    (["--seed", "3"], ["play", "--seed", "3"]),
    (["--port", "9000", "--state", "328"], ["--port", "9000", "play", "--state", "328"]),
    (["--code=abcd", "--saves", "d", "--seed", "1"], ["--code=abcd", "--saves", "d", "play", "--seed", "1"]),
    (["watch", "--agent", "q"], ["watch", "--agent", "q"]),
    (["--port", "9000"], ["--port", "9000"]),
    (["--help"], ["--help"]),
])
def test_plays_options_work_without_the_word_play(given, meant):
    from taxi_tui.cli.parser import build_parser, with_default_command

    assert with_default_command(["serve", *given]) == ["serve", *meant]
    if "--help" not in given:
        build_parser().parse_args(["serve", *meant])


def test_serves_own_options_after_the_command_are_said_to_be_misplaced(tmp_path):
    with pytest.raises(TaxiTuiError, match="--port before the command"):
        child_argv("play", ["--seed", "3", "--port", "8111"], tmp_path)


def test_behind_a_reverse_proxy_the_students_address_decides_who_can_join():
    assert only_this_machine("127.0.0.1", None)
    assert only_this_machine("127.0.0.1", "http://localhost:8000")
    assert not only_this_machine("127.0.0.1", "https://class.example.org")  # so a code is made
    assert not only_this_machine("0.0.0.0", None)


@pytest.mark.parametrize("command, args, word", [
    ("lesson", ["--pages", "/nonexistent"], "not a folder of lesson pages"),
    ("lesson", ["--page", "50"], "pages 1 to"),
    ("play", ["--qtable", "/nonexistent.npz"], "no such file"),
    ("play", ["--state", "9999"], "out of range"),
    ("watch", ["--env", "Blackjack-v1"], "not a tabular env"),
])
def test_the_served_command_is_checked_as_it_checks_itself_before_any_tab_opens(capsys, tmp_path, command, args,
                                                                                  word):
    """A command that would stop at start would be a blank page in every tab: the server says so once."""
    with pytest.raises(TaxiTuiError, match=word):
        child_argv(command, args, tmp_path)
    code, err = run_cli(capsys, "serve", "--port", "8124", "--saves", str(tmp_path), command, *args)
    assert code == 2 and "would stop at start" in err and word in err and len(err.strip().splitlines()) == 1


def test_the_code_can_come_from_a_file_or_the_environment_so_it_is_not_in_ps(capsys, tmp_path):
    given = tmp_path / "code.txt"
    given.write_text("from-the-file\nignored\n")
    assert join_code(argparse.Namespace(code=None, code_file=given), loopback=True) == "from-the-file"
    assert join_code(argparse.Namespace(code=None, code_file=None), loopback=True,
                     environ={"TAXI_TUI_CODE": "from-the-env "}) == "from-the-env"
    assert join_code(argparse.Namespace(code="on-the-line", code_file=None), loopback=False,
                     environ={"TAXI_TUI_CODE": "from-the-env"}) == "on-the-line"
    for bad, where in ((None, "--code-file"), ("x", "--code-file")):
        path = tmp_path / "missing" if bad is None else tmp_path / "short.txt"
        if bad is not None:
            path.write_text(bad)
        with pytest.raises(TaxiTuiError, match=where):
            join_code(argparse.Namespace(code=None, code_file=path), loopback=True)
    with pytest.raises(TaxiTuiError, match=r"\$TAXI_TUI_CODE"):
        join_code(argparse.Namespace(code=None, code_file=None), loopback=True, environ={"TAXI_TUI_CODE": "a b"})
    code, err = run_cli(capsys, "serve", "--code", "abcd", "--code-file", str(given))
    assert code == 2 and "not allowed with" in err and len(err.strip().splitlines()) == 1
