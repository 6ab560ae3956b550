"""The quiz: "what would the agent do here?". A state is shown, the student names an action, and the
real table answers: its greedy action(s), and the exact optimum's, so an under-trained table's
mistakes show too.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from taxi_tui.engine.rl.policy import TIE, terminal_states


@dataclass(frozen=True)
class Answer:
    """One question answered: the guess, the table's best actions, the optimum's best actions."""

    state: int
    guess: int
    greedy: tuple[int, ...]
    optimal: tuple[int, ...]

    @property
    def right(self) -> bool:
        """The guess is what the trained agent does (any of its best actions on a tie)."""
        return self.guess in self.greedy

    @property
    def table_optimal(self) -> bool:
        """The table's greedy agent (the first of its best) takes an optimal action here."""
        return self.greedy[0] in self.optimal


#: Decimals the Q-values panel prints at the least (:func:`~taxi_tui.widgets.q_values.figure`).
SHOWN_DECIMALS = 2


def best_actions(row: np.ndarray) -> tuple[int, ...]:
    """The actions whose value is the best of ``row`` (several on a tie)."""
    return tuple(int(a) for a in np.flatnonzero(row >= row.max() - TIE))


def told_apart(row: np.ndarray, decimals: int = SHOWN_DECIMALS) -> bool:
    """Whether ``row`` printed at ``decimals`` shows its best action(s) above every other one: with
    gamma 0.6 far from the passenger all values read -2.49, and a wrong guess would look as good."""
    best = set(best_actions(row))
    shown = f"{row.max():.{decimals}f}"
    return len(best) < len(row) and all(f"{v:.{decimals}f}" != shown for a, v in enumerate(row) if a not in best)


class Quiz:
    """Questions on ``q`` (the trained table) over ``env``'s states; ``optimal_q`` is the exact optimum.

    States are drawn from ``rng`` among those an episode can be in (not ended, not delivered) whose
    values, as the Q panel prints them, tell the best action from the others (:func:`told_apart`);
    where no state does, among all of them.
    """

    def __init__(self, env: gym.Env, q: np.ndarray, optimal_q: np.ndarray, rng: np.random.Generator) -> None:
        self.env, self.q, self.optimal_q, self.rng = env, q, optimal_q, rng
        live = np.flatnonzero(~terminal_states(env))
        clear = np.array([s for s in live if told_apart(q[s])], dtype=np.int64)
        self.states = clear if clear.size else live
        self.answers: list[Answer] = []
        self.state = self.draw()

    def draw(self) -> int:
        """A new question: a state drawn at random."""
        self.state = int(self.rng.choice(self.states))
        return self.state

    def ask(self, state: int) -> None:
        """Ask about ``state`` instead (chosen in the editor)."""
        self.state = int(state)

    def answer(self, guess: int) -> Answer:
        """Score ``guess`` for the current state."""
        answer = Answer(self.state, int(guess), best_actions(self.q[self.state]), best_actions(self.optimal_q[self.state]))
        self.answers.append(answer)
        return answer

    @property
    def score(self) -> tuple[int, int]:
        """(right answers, questions answered)."""
        return sum(a.right for a in self.answers), len(self.answers)

    @property
    def table_mistakes(self) -> int:
        """Questions where the table's greedy action was not an optimal one."""
        return sum(not a.table_optimal for a in self.answers)


def class_question(quiz: Quiz, here: int | None = None) -> tuple[int, tuple[int, ...]]:
    """The state a presenter asks the class about, and its right answers (the table's best actions):
    ``here`` (the board's state) when the values tell its best action apart, else one drawn."""
    state = here if here is not None and here in set(quiz.states.tolist()) else quiz.draw()
    quiz.ask(state)
    return state, best_actions(quiz.q[state])
