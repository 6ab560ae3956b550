"""The learning loop as code, the line just run highlighted and the values it made beside it."""

from __future__ import annotations

import textwrap

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.engine.teaching.code_view import EPSILON_GREEDY, GLOSSARY, CodeFrame
from taxi_tui.widgets.panel import Panel

#: The loop's first lines, kept in view when the panel is too short for all of it.
HEAD_LINES = 2


class CodePanel(Panel):
    """The loop of a :class:`~taxi_tui.engine.teaching.code_view.CodeFrame`, fed through ``frame``.

    A note goes beside its line where it fits, else under it. When the panel is too short for all of
    it, the loop's head and the rows around the highlighted line are shown (no scrollbar takes a column
    from the code).
    """

    COMPONENT_CLASSES = Panel.COMPONENT_CLASSES | {"code--current", "code--note"}

    DEFAULT_CSS = """
    CodePanel {
        height: 1fr;
        & > .code--current { background: $accent 35%; color: $foreground; text-style: bold; }
        & > .code--note { color: $text-success; }
    }
    """

    TITLE = "The loop that runs"

    frame: reactive[CodeFrame | None] = reactive(None, always_update=True)

    def rows(self) -> list[Content]:
        f = self.frame
        if f is None:
            return []
        width = max(20, self.size.width)  # the content's width: border and padding are outside it
        rows: list[Content] = []
        current = head = 0
        for i, line in enumerate(f.program.lines):
            if i == HEAD_LINES:
                head = len(rows)
            note = f.notes.get(i)
            style = self.component_style("code--current") if i == f.line else self.style("value")
            if i == f.line:
                current = len(rows)
            text = line[:width]
            if note is not None and len(text) + 4 + len(note) <= width:
                rows.append(Content.assemble((text, style), ("  # " + note, self.component_style("code--note"))))
                continue
            rows.append(Content.styled(text.ljust(width) if i == f.line else text, style))
            if note is not None:
                indent = " " * (len(line) - len(line.lstrip()) + 2)
                rows += [Content.styled(part, self.component_style("code--note"))
                         for part in textwrap.wrap("# " + note, width, initial_indent=indent,
                                                   subsequent_indent=indent + "  ")]
        glossary = " ".join(part for part in (GLOSSARY[f.program.algorithm], EPSILON_GREEDY) if part)
        said = [self.line(part, "muted") for part in textwrap.wrap(glossary, width)]
        room = max(1, self.size.height)
        if len(rows) + len(said) <= room:
            return rows + said
        if len(rows) <= room:
            return rows
        # The highlighted line stays in sight, a third of the way down, and the loop's head (which
        # episode, its alpha, gamma and epsilon) above it, with a row saying what is left out between.
        top = min(max(0, current - room // 3), len(rows) - room)
        window = room - head - 1
        if top == 0 or window < 1 or current < head:
            return rows[top:top + room]
        top = min(max(head + 1, current - window // 3), len(rows) - window)
        return rows[:head] + [self.line("    ⋮", "muted")] + rows[top:top + window]
