"""The tutorial's learning loop as students read it, one for each algorithm, and where the learner is in it.

Each :class:`Program` is the loop written out as plain Python, short enough for a slide; its lines are
marked with the learner's phases (:data:`~taxi_tui.engine.rl.qlearning.PHASES`), so the Learn screen can
highlight the line being run. :func:`run_program` runs that very text: the tests check that it learns
the learner's table bit for bit, so what is shown is what runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from taxi_tui.engine.rl.agents import agent_rng, choose_action
from taxi_tui.engine.teaching.update_lines import num

_HEAD = """\
for episode in range(episodes):
    alpha, gamma, epsilon = schedules[episode]
    state, _ = env.reset(seed=seed if episode == 0 else None)
"""
_CHOOSE = """\
        u = rng.random()
        action = epsilon_greedy(q[state], epsilon, u)
"""
_STEP = """\
        next_state, reward, terminated, truncated, _ = env.step(action)
"""
_TAIL = """\
        if terminated or truncated:
            break
        state = next_state
"""

_SOURCES = {
    "q-learning": _HEAD + "    while True:\n" + _CHOOSE + _STEP + """\
        future = 0.0 if terminated else q[next_state].max()
        target = reward + gamma * future
        q[state, action] = (1 - alpha) * q[state, action] + alpha * target
""" + _TAIL,
    "sarsa": _HEAD + """\
    u = rng.random()
    action = epsilon_greedy(q[state], epsilon, u)
    while True:
""" + _STEP + """\
        if terminated:
            future = 0.0
        else:
            u = rng.random()
            next_action = epsilon_greedy(q[next_state], epsilon, u)
            future = q[next_state, next_action]
        target = reward + gamma * future
        q[state, action] = (1 - alpha) * q[state, action] + alpha * target
        if terminated or truncated:
            break
        state, action = next_state, next_action
""",
    "expected-sarsa": _HEAD + "    while True:\n" + _CHOOSE + _STEP + """\
        if terminated:
            future = 0.0
        else:
            row = q[next_state]
            future = epsilon * row.mean() + (1 - epsilon) * row.max()
        target = reward + gamma * future
        q[state, action] = (1 - alpha) * q[state, action] + alpha * target
""" + _TAIL,
    "double-q": _HEAD + "    while True:\n" + _CHOOSE + _STEP + """\
        q1, q2 = (qa, qb) if rng.random() < 0.5 else (qb, qa)
        best = q1[next_state].argmax()
        future = 0.0 if terminated else q2[next_state, best]
        target = reward + gamma * future
        q1[state, action] = (1 - alpha) * q1[state, action] + alpha * target
        q[state, action] = 0.5 * (qa[state, action] + qb[state, action])
""" + _TAIL,
}

#: What names in the loops stand for, said once under the code.
GLOSSARY = {
    "q-learning": "",
    "sarsa": "SARSA bootstraps on the next action, drawn now and taken next.",
    "expected-sarsa": "Expected SARSA bootstraps on the epsilon-greedy mean of Q(s').",
    "double-q": "Double Q: a coin picks the table that learns (q1); the other (q2) values its best action; "
                "the agent acts on q, their mean.",
}
EPSILON_GREEDY = ("epsilon_greedy(row, epsilon, u): u < epsilon explores (a random action), else the row's "
                  "best action (ties broken at random); rng is the agent's own generator, apart from the env's.")


@dataclass(frozen=True)
class Program:
    """One algorithm's loop: its lines and, for each phase, the line that runs it."""

    algorithm: str
    lines: tuple[str, ...]
    #: The line of each phase; SARSA's choice of a later step is the ``state, action = ...`` line
    #: (the action was drawn at the previous update), see :meth:`line_of`.
    marks: dict[str, int]

    @property
    def source(self) -> str:
        return "\n".join(self.lines) + "\n"

    def line_of(self, phase: str | None, drew: bool = True) -> int | None:
        """The line that ran ``phase`` (None: nothing has run yet); ``drew``: whether the choice drew
        its action then (SARSA's later choices take the one drawn at the update before)."""
        if phase is None:
            return None
        if phase == "choose" and not drew and "take" in self.marks:
            return self.marks["take"]
        return self.marks[phase]

    def find(self, text: str) -> int:
        """The first line that holds ``text``."""
        return next(i for i, line in enumerate(self.lines) if text in line)


def _program(algorithm: str) -> Program:
    lines = tuple(_SOURCES[algorithm].splitlines())
    prog = Program(algorithm, lines, {})
    first_choice = "action = epsilon_greedy(q[state]"
    marks = {"reset": prog.find("env.reset"), "choose": prog.find(first_choice), "step": prog.find("env.step"),
             "update": prog.find("(1 - alpha)"), "end": prog.find("break")}
    if algorithm == "sarsa":
        marks["take"] = prog.find("state, action = next_state")
    return Program(algorithm, lines, marks)


PROGRAMS: dict[str, Program] = {name: _program(name) for name in _SOURCES}


def program_for(algorithm: str) -> Program | None:
    """The loop of ``algorithm``, or None where none is written out (the planners: their planning
    is shown by the update line; a model-free loop in their place would not be the code that runs)."""
    return PROGRAMS.get(algorithm)


def epsilon_greedy(row, epsilon: float, u: float) -> int:
    """The action :func:`~taxi_tui.engine.rl.agents.choose_action` picks for draw ``u``."""
    return choose_action(row, epsilon, u)[0]


def run_program(program: Program, env, config, q, tables=None) -> dict[str, Any]:
    """Run ``program`` for all of ``config``'s episodes on ``env``, learning into ``q`` in place
    (Double Q: into ``tables``, q their mean); the names it ended with.

    ``config`` is a :class:`~taxi_tui.engine.rl.qlearning.TrainConfig` with a seed: the loop draws from
    the agent's generator for it and resets the env with it, as the learner does.
    """
    alphas, gammas, epsilons = config.schedule_arrays()
    names: dict[str, Any] = {
        "episodes": config.episodes, "schedules": list(zip(alphas, gammas, epsilons)), "env": env,
        "seed": config.seed, "rng": agent_rng(config.seed), "q": q, "epsilon_greedy": epsilon_greedy,
    }
    if tables is not None:
        names["qa"], names["qb"] = tables[0], tables[1]
    exec(compile(program.source, f"<{program.algorithm} loop>", "exec"), names)  # noqa: S102 - our own text
    return names


@dataclass(frozen=True)
class CodeFrame:
    """What the code view shows for one moment: the loop, the line just run, the values beside lines."""

    program: Program
    #: The line of the phase the learner ran last (None before it ran any).
    line: int | None
    notes: dict[int, str]


#: The phases of one pass through the inner loop, in order: what has run of the pass under way.
_PASS = ("choose", "step", "update", "end")


def code_frame(learner, action_names: tuple[str, ...]) -> CodeFrame | None:
    """Where ``learner`` (a :class:`~taxi_tui.engine.rl.qlearning.StepLearner`) stands in its loop,
    with the values of the pass under way beside the lines that made them (None: no loop written out)."""
    program = program_for(learner.algorithm)
    if program is None:
        return None
    phase = learner.phase
    a, explored, u, _ = learner.choice
    drew = learner.drew
    notes: dict[int, str] = {}
    name = _namer(action_names)
    last = learner.last_update if phase in ("update", "end") else None
    episode = last.episode if last is not None else min(learner.episode, learner.config.episodes - 1)
    notes[0] = f"episode = {episode}"
    alpha, gamma, eps = (float(x[episode]) for x in (learner.alphas, learner.gammas, learner.epsilons))
    notes[1] = f"{num(alpha)}, {num(gamma)}, {num(eps)}"
    if phase == "reset":
        notes[program.marks["reset"]] = f"state = {learner.state}"
    ran = _PASS[:_PASS.index(phase) + 1] if phase in _PASS else ()
    if "choose" in ran:
        how = "explored" if explored else "greedy"
        line = program.line_of("choose", drew)
        if not drew:
            notes[line] = f"state = {learner.state}, action = {name(a)} (drawn by the update before)"
        else:
            notes[line - 1] = f"u = {u:.3f}" + (" < epsilon" if explored else "")
            notes[line] = f"action = {name(a)}, {how}"
    if "step" in ran:
        s2, r, terminated, truncated = learner.outcome
        notes[program.marks["step"]] = (f"next_state = {s2}, reward = {r:g}"
                                        + (", terminated" if terminated else ", truncated" if truncated else ""))
    if last is not None:
        notes.update(_update_notes(program, last, name))
    if phase == "end" and last is not None:
        notes[program.marks["end"]] = "terminated" if last.terminated else "truncated"
    return CodeFrame(program, program.line_of(phase, drew), notes)


def _namer(action_names: tuple[str, ...]):
    def name(a: int) -> str:
        return f"{a} ({action_names[a]})" if 0 <= a < len(action_names) else str(a)
    return name


def _update_notes(program: Program, u, name) -> dict[int, str]:
    """The values the update lines made, for the update ``u``."""
    find = program.find
    notes = {find("target = "): f"target = {num(u.reward + u.gamma * u.next_max)}",
             program.marks["update"]: f"Q[{u.state}, {name(u.action)}]: {num(u.old_q)} -> {num(u.new_q)}"}
    if program.algorithm == "sarsa":
        if not u.terminated:
            line = find("next_action = ")
            notes[line - 1] = f"u = {u.next_draw:.3f}" + (" < epsilon" if u.next_explored else "")
            notes[line] = f"next_action = {name(u.next_action)}, {'explored' if u.next_explored else 'greedy'}"
            notes[find("future = q[")] = f"future = {num(u.next_max)}"
        else:
            notes[find("future = 0.0")] = "future = 0"
    elif program.algorithm == "double-q":
        notes[find("q1, q2 = ")] = f"q1 = {'qa' if u.table == 0 else 'qb'} (coin {u.coin:.3f})"
        if not u.terminated:
            notes[find("best = ")] = f"best = {name(u.next_action)}"
        notes[find("future = ")] = f"future = {num(u.next_max)}"
    elif program.algorithm == "expected-sarsa":
        if u.terminated:
            notes[find("future = 0.0")] = "future = 0"
        else:
            notes[find("future = epsilon")] = (f"future = {num(u.epsilon)} * {num(u.next_mean)} + "
                                               f"{num(1 - u.epsilon)} * {num(u.next_best)} = {num(u.next_max)}")
    else:
        notes[find("future = ")] = f"future = {num(u.next_max)}"
    return notes
