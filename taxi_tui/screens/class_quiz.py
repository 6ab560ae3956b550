"""The class quiz: the question the presenter posed, on every following tab and on the presenter's.

A student's :class:`ClassQuestionScreen` shows the state on the grid and takes one key for the
answer (the arrows, ``p``, ``d``, or the action's number), which is one row in the class file; when
the presenter reveals it, the right answer and the Q-values that decide it. The presenter's
:class:`ClassTallyScreen` shows the tally live, a bar per answer and who has not answered, and
reveals it (``r``). Both read the class file when it changes (a student's when the presenter's tab
rings it, see :class:`~taxi_tui.widgets.class_watch.ClassWatch`), and a student's closes by itself
when the presenter puts the question away.
"""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import Header, Static

from taxi_tui.engine.rl.env_facts import EnvFacts
from taxi_tui.engine.rl.envs import EnvConfig, action_mask, decode_state, make_env
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.teaching.class_db import ClassError, Question, Seat
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.class_watch import CLASS_FILE_ERRORS, ClassWatch, class_file, say_class_file_failed
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.taxi_grid import TaxiGrid

ASK = "What would the agent do here? Press its key: the arrows, p, d, or its number."
#: Keys that name an action, by the action's name in any of the grid families.
NAMED_KEYS = {"down": ("south", "down"), "up": ("north", "up"), "right": ("east", "right"),
              "left": ("west", "left"), "p": ("pickup",), "d": ("dropoff",)}
#: The width of the tally's longest bar.
BAR = 30


def choice_for(key: str, choices: tuple[str, ...]) -> int | None:
    """The choice ``key`` names (its number, or an arrow, p or d by the action's name), or None."""
    if key.isdigit() and int(key) < len(choices):
        return int(key)
    names = NAMED_KEYS.get(key, ())
    return next((i for i, name in enumerate(choices) if name.lower() in names), None)


class ClassQuizScreen(TaxiScreen):
    """The posed question's state, its prompt, and (once revealed) its Q-values."""

    AUTO_FOCUS = ""

    DEFAULT_CSS = """
    ClassQuizScreen {
        layout: vertical;
        background: $background;
        #class-quiz-body { height: 1fr; }
        #class-quiz-grid { width: 1fr; }
        #class-quiz-side { width: 54; }
        .class-quiz-text { height: auto; padding: 0 1; }
        #class-quiz-verdict.-right { color: $text-success; text-style: bold; }
        #class-quiz-verdict.-wrong { color: $text-error; text-style: bold; }
        #class-quiz-tally { color: $text-accent; }
    }
    """

    def __init__(self, seat: Seat, question: Question) -> None:
        super().__init__()
        self.seat, self.db, self.asked = seat, seat.db, question
        # The env as the presenter's board ran it (its map, its rewards): the state is one of its states.
        self.env = make_env(EnvConfig.from_json(question.config, "the question's env"))
        if not 0 <= question.state < self.env.observation_space.n:
            raise ClassError(f"question {question.id}: state {question.state} is not a state of {question.env}")
        self.revealed = False
        self._watch = ClassWatch(self.db, self.poll, rung=not seat.teacher)

    def compose(self) -> ComposeResult:
        env, state = self.env, self.asked.state
        yield Header()
        with Horizontal(id="class-quiz-body"):
            with Vertical(id="class-quiz-grid"):
                yield TaxiGrid(GridMap.from_env(env), decode_state(env, state))
            with Vertical(id="class-quiz-side"):
                yield Static(id="class-quiz-prompt", classes="class-quiz-text", markup=False)
                yield Static(id="class-quiz-verdict", classes="class-quiz-text", markup=False)
                yield Static(id="class-quiz-tally", classes="class-quiz-text", markup=False)
                q = QValues(self.asked.choices, EnvFacts.of(env).reward_scale, id="class-quiz-q")
                q.missing = "The values show when the teacher reveals the answer."
                yield q
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = f"taxi-tui: the class quiz (question {self.asked.id})"
        self.sub_title = f"{self.asked.env}, state {self.asked.state}"
        self._watch.start(self)
        with class_file(self):
            self.poll()

    def on_unmount(self) -> None:
        self._watch.stop()

    def poll(self) -> None:
        """Read the class file: the tally, the reveal, the question put away."""

    def say(self, widget_id: str, text: str) -> None:
        self.query_one(f"#{widget_id}", Static).update(Text(text))

    def reveal(self) -> None:
        """Show the right answer and the Q-values that decide it."""
        self.revealed = True
        asked = self.asked
        q = self.query_one(QValues)
        q.values, q.state = asked.q, asked.state
        q.mask = tuple(int(b) for b in action_mask(self.env, asked.state))

    def right_text(self) -> str:
        return " or ".join(self.asked.choices[r] for r in self.asked.rights)


class ClassQuestionScreen(ClassQuizScreen):
    """A student's: one key answers (another key changes it, until the reveal)."""

    BINDINGS = [
        *(Binding(key, f"answer('{key}')", label, show=False, tooltip=f"Answer: {label}.")
          for key, label in (("down", "South"), ("up", "North"), ("right", "East"), ("left", "West"))),
        Binding("p", "answer('p')", "Pickup", tooltip="Answer: pick the passenger up."),
        Binding("d", "answer('d')", "Dropoff", tooltip="Answer: drop the passenger off."),
        *(Binding(str(n), f"answer('{n}')", f"Action {n}", show=False, tooltip=f"Answer: action {n}.")
          for n in range(8)),
        Binding("escape", "close", "Back", tooltip="Back to the lesson (the question stays unanswered)."),
    ]

    def on_mount(self) -> None:
        # (The base's on_mount runs too: Textual calls the handler of each class.)
        self.say("class-quiz-prompt", ASK)

    def action_answer(self, key: str) -> None:
        """Answer with the action ``key`` names (one row in the class file, replaced by a later key)."""
        choice = choice_for(key, self.asked.choices)
        if choice is None or self.revealed:
            return
        try:
            self.db.answer(self.asked.id, self.seat.session, choice)
        except ClassError:
            self.notify("This question is closed.", timeout=2)
            return
        except CLASS_FILE_ERRORS as exc:
            say_class_file_failed(self, exc)
            return
        self.say("class-quiz-verdict", f"Your answer: {self.asked.choices[choice]}. Waiting for the teacher.")

    def poll(self) -> None:
        lead = self.db.lead()
        if lead is None or lead.question != self.asked.id:
            if self.is_current:
                self.dismiss()  # the teacher put it away (or turned the page)
            return
        asked = self.db.question(self.asked.id)
        if asked is not None and asked.revealed and not self.revealed:
            self.reveal()
            mine = self.db.my_answer(asked.id, self.seat.session)
            verdict = self.query_one("#class-quiz-verdict", Static)
            if mine is None:
                verdict.update(Text(f"The agent takes {self.right_text()}."))
            else:
                right = mine in asked.rights
                verdict.update(Text(f"{'Right' if right else 'Not this time'}: you said {asked.choices[mine]}, "
                                    f"the agent takes {self.right_text()}."))
                verdict.set_class(right, "-right")
                verdict.set_class(not right, "-wrong")

    def action_close(self) -> None:
        self.dismiss()


class ClassTallyScreen(ClassQuizScreen):
    """The presenter's: the tally as it comes in; ``r`` reveals, escape puts the question away."""

    BINDINGS = [
        Binding("r", "reveal", "Reveal", tooltip="Show the class the right answer and the Q-values."),
        Binding("escape", "close", "Put away", tooltip="Put the question away: the class goes back to the page."),
    ]

    def on_mount(self) -> None:
        self.say("class-quiz-prompt", "Asked of the class: what would the agent do here? r reveals the answer.")

    def poll(self) -> None:
        tally = self.db.tally(self.asked.id)
        if tally is None:
            return
        answered, total = len(tally.answered), len(tally.answered) + len(tally.waiting)
        self.say("class-quiz-verdict", f"{answered} of {total} answered"
                 + (f" · the agent takes {self.right_text()}" if self.revealed else ""))
        most = max(max(tally.counts), 1)
        width = max(len(name) for name in self.asked.choices)
        lines = []
        for i, (name, count) in enumerate(zip(self.asked.choices, tally.counts)):
            mark = " ✓" if self.revealed and i in self.asked.rights else ""
            lines.append(f"{i} {name.ljust(width)} {'█' * round(BAR * count / most):<{BAR}} {count}{mark}")
        waiting = ", ".join(tally.waiting) if tally.waiting else "nobody"
        lines.append(f"Not answered yet: {waiting}")
        self.say("class-quiz-tally", "\n".join(lines))

    def action_reveal(self) -> None:
        """Reveal the answer to every following tab, with the Q-values that decide it."""
        with class_file(self):
            self.db.reveal(self.asked.id)
            self.reveal()
            self.poll()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        return False if action == "reveal" and self.revealed else super().check_action(action, parameters)

    def action_close(self) -> None:
        with class_file(self):
            self.db.put_away()
            self.dismiss()
