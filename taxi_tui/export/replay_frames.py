"""A replay's moments as scenes: the grid after each step, with the step counter, the reward so far
and the penalties above it and what the last step did below."""

from __future__ import annotations

from taxi_tui.engine.errors import printable
from taxi_tui.engine.files.replay import Replay
from taxi_tui.engine.rl.envs import action_names, decode_state, make_env, penalty_names
from taxi_tui.engine.rl.episode import StepRecord, Tally
from taxi_tui.engine.rl.evaluate import reached_goal
from taxi_tui.engine.rl.grid_map import DIRECTIONS, GridMap
from taxi_tui.export.grid_scene import (
    GridBox,
    cell_size,
    draw_lines,
    draw_pieces,
    draw_tiles,
)
from taxi_tui.export.palette import Palette
from taxi_tui.export.scene import Label, Scene
from taxi_tui.widgets.grid_pieces import Pieces

MARGIN, HEADER, FOOTER = 16, 76, 40
#: Text sizes in pixels: the counter, the figures beside and under it.
BIG, SMALL = 22, 17
#: How an episode's end is told where "the goal" or "the end" says too little.
ENDINGS = {("taxi", True): ": delivered", ("frozenlake", False): ": a hole"}


class ReplayFrames:
    """Draws ``replay`` at any position 0 (the start state) to ``length`` (after the last step)."""

    def __init__(self, replay: Replay, pal: Palette) -> None:
        self.replay = replay
        self.pal = pal
        env = make_env(replay.env)
        self.grid = GridMap.from_env(env)
        self.names = action_names(env)
        self.decoded = [decode_state(env, s) for s in replay.states]
        self.records = replay.records()
        env.close()
        cell = cell_size(self.grid)
        self.box = GridBox(MARGIN, HEADER, cell)
        self.width = int(2 * MARGIN + self.grid.cols * cell)
        self.height = int(HEADER + self.grid.rows * cell + FOOTER)

    @property
    def length(self) -> int:
        return len(self.records)

    def scene(self, position: int) -> Scene:
        """The picture after ``position`` steps."""
        pal, grid = self.pal, self.grid
        last = self.records[position - 1] if position else None
        scene = Scene(self.width, self.height, pal["background"])
        draw_tiles(scene, grid, self.box, pal)
        draw_lines(scene, grid, self.box, pal)
        pieces = Pieces(
            self.decoded[position],
            bump=DIRECTIONS.get(self.names[last.action]) if last is not None and last.bump else None,
            penalty=bool(last is not None and last.penalty),
            done=bool(last is not None and (last.terminated or last.truncated)),
            slipped=bool(last is not None and last.slipped),
        )
        draw_pieces(scene, grid, self.box, pieces, pal)
        self._draw_text(scene, position, last)
        return scene

    def _draw_text(self, scene: Scene, position: int, last: StepRecord | None) -> None:
        pal, right = self.pal, self.width - MARGIN
        tally = last.tally if last is not None else Tally()
        scene.add(Label(MARGIN, 24, f"Step {position} / {self.length}", pal["text"], BIG, bold=True, anchor="l"),
                  Label(right, 24, printable(self.replay.env.id), pal["muted"], SMALL, anchor="r"),
                  Label(MARGIN, 54, f"reward {tally.total_reward:g}", pal["text"], SMALL, anchor="l"))
        names = penalty_names(self.grid.family)
        if names is not None:
            label = f"{tally.penalties} {names[0] if tally.penalties == 1 else names[1]}"
            colour = pal["error-text"] if tally.penalties else pal["text"]
            scene.add(Label(right, 54, label, colour, SMALL, bold=bool(tally.penalties), anchor="r"))
        scene.add(Label(self.width / 2, self.height - FOOTER / 2, self._outcome(position, last), pal["muted"], SMALL))

    def _outcome(self, position: int, last: StepRecord | None) -> str:
        """What the last step did: ``north -1``, ``pickup -10 (penalty)``, ``dropoff +20: delivered``."""
        if last is None:
            return f"start state {self.replay.start_state}"
        text = f"{self.names[last.action]} {last.reward:+g}"
        if last.penalty:
            text += f" ({penalty_names(self.grid.family)[0]})"
        elif last.bump:
            text += " (a wall)" if self.grid.family == "taxi" else " (the edge)"
        if last.terminated:
            goal = reached_goal(self.replay.env, last)
            text += ENDINGS.get((self.grid.family, goal), ": the goal" if goal else ": the end")
        elif last.truncated:
            text += ": out of time"
        return text
