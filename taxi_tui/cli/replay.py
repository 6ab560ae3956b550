"""``taxi-tui replay PATH``: open a replay file in the viewer (or only check it, with ``--check``)."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import add_saves_option, add_theme_option, float_in, path_arg


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    parser.add_argument("path", type=path_arg, metavar="PATH", help="a replay .json file")
    parser.add_argument("--check", action="store_true",
                        help="re-simulate without opening the viewer: exit 0 if the file matches, 1 if not")
    parser.add_argument("--export", type=path_arg, metavar="OUT",
                        help="write the replay instead of opening the viewer: OUT.gif (every step), OUT.cast "
                             "(asciinema, the viewer playing it) or OUT.svg (one step, see --step)")
    parser.add_argument("--step", type=int, metavar="K", help="--export to .svg: the step drawn (default: the last)")
    parser.add_argument("--speed", type=float_in(0.5, 50, "speed"), default=4.0, metavar="N",
                        help="--export to .gif or .cast: steps per second (default 4)")
    add_theme_option(parser)
    add_saves_option(parser)
    parser.epilog = ("example: taxi-tui replay saves/replay-taxi-v4-q-20250101-120000-seed0.json   "
                     "(--export episode.gif for slides)")


def run(args: argparse.Namespace) -> int:
    from taxi_tui.engine.errors import printable
    from taxi_tui.engine.files.replay import load_replay, resimulate
    from taxi_tui.engine.files.saves import saves_dir

    # Load before any screen starts, so a bad file is one line on stderr and exit 2.
    saves = saves_dir(args.saves)
    replay = load_replay(args.path, saves=saves)
    check = resimulate(replay)
    if args.export is not None:
        from taxi_tui.cli.output import progress
        from taxi_tui.export.replay_export import export_replay

        # A cast records the viewer one step at a time (a 500-step replay takes half a minute).
        casting = args.export.suffix.lower() == ".cast"
        with progress("recording the replay viewer", len(replay.steps), quiet=not casting) as update:
            done = export_replay(replay, check, args.export, step=args.step, theme=args.theme, speed=args.speed,
                                 saves=saves, on_progress=lambda steps, _total: update(steps))
        print(done)
        return 0
    if args.check:
        s = replay.summary
        drivers = "+".join(d.kind for d in replay.drivers)
        print(printable(f"{args.path}: {replay.env.id} {drivers}, seed {replay.seed}, {s.timesteps} steps, "
                        f"{s.penalties} {'penalty' if s.penalties == 1 else 'penalties'}, reward {s.total_reward:g}, "
                        f"{'delivered' if s.delivered else 'not delivered'}"))
        print("matches: re-simulated step for step" if check.matches else f"differs at {printable(check.reason)}")
        return 0 if check.matches else 1
    from taxi_tui.app import TaxiApp
    from taxi_tui.settings import ReplaySettings

    app = TaxiApp(ReplaySettings(saves=saves, replay=replay, check=check))
    return int(app.run() or 0)
