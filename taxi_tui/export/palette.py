"""A theme's colours resolved to plain RGB, for pictures drawn outside the terminal.

The grid's CSS names theme variables, some of them see-through (``#e5484d 30%``): here each is
blended over what it lies on in the app, so a picture shows the colours the terminal shows.
"""

from __future__ import annotations

from dataclasses import dataclass

from textual.color import Color
from textual.theme import BUILTIN_THEMES, Theme

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.theme import HIGH_CONTRAST, THEMES, variables


@dataclass(frozen=True)
class Palette:
    """Colours as ``#rrggbb``, by the name of what they paint; ``dark``: a dark theme's."""

    dark: bool
    colours: dict[str, str]

    def __getitem__(self, name: str) -> str:
        return self.colours[name]


def theme_of(name: str) -> Theme:
    """The Textual theme called ``name``: taxi-tui's high contrast, or any of Textual's own."""
    if name == HIGH_CONTRAST.name:
        return HIGH_CONTRAST
    # The ANSI themes are the terminal's own colours, which no picture can know.
    known = sorted(n for n in BUILTIN_THEMES if n not in THEMES and not n.startswith("ansi-"))
    if name not in known and name not in THEMES:
        raise TaxiTuiError(f"no theme {name!r} for a picture: choose {', '.join(THEMES)} or another of "
                           f"Textual's ({', '.join(known[:4])} ...)")
    return BUILTIN_THEMES[name]


def palette(name: str = "textual-dark") -> Palette:
    """The colours of theme ``name``, as the grid's CSS (:mod:`taxi_tui.widgets.taxi_grid`) uses them."""
    theme = theme_of(name)
    found = {**theme.to_color_system().generate(), **variables(theme.dark), **theme.variables}
    background = _solid(found["background"], "#000000")
    panel = _solid(found["panel"], background)
    foreground = _solid(found["foreground"], background)

    def over(variable: str, base: str = background) -> str:
        return _solid(found[variable], base)

    colours = {
        "background": background, "floor": panel, "wall": foreground, "text": foreground,
        "gap": _blend(foreground, panel, 0.25), "muted": _blend(foreground, background, 0.6),
        "error": over("error"), "error-text": over("text-error"), "accent": over("accent"),
        "success": over("success"), "primary": over("primary"), "secondary": over("secondary"),
        "warning": over("warning"), "faint": _blend(foreground, background, 0.35),
        "ink": over("taxi-ink"), "taxi-empty": over("taxi-empty"), "taxi-loaded": over("taxi-loaded"),
        "passenger": over("taxi-passenger"), "destination": over("taxi-destination"),
        "start": panel,
    }
    for pad in "rgyb":
        colours[f"pad-{pad}"] = over(f"taxi-pad-{pad}")
        colours[f"pad-{pad}-tile"] = over(f"taxi-pad-{pad}-tile")
    for kind in ("ice", "hole", "goal", "cliff"):
        colours[kind] = over(f"taxi-{kind}")
        colours[f"{kind}-tile"] = over(f"taxi-{kind}-tile")
    for i in range(5):
        colours[f"heat-{i}"] = over(f"taxi-heat-{i}")
    colours["map-fresh"] = over("taxi-map-fresh")
    colours["map-end"] = over("taxi-map-end")
    return Palette(theme.dark, colours)


def _solid(value: str, base: str) -> str:
    """``value`` (``#rgb``, ``#rrggbb``, a name, with an optional ``NN%`` of opacity) laid over ``base``."""
    colour, _, alpha = value.strip().partition(" ")
    parsed = Color.parse(colour)
    opacity = float(alpha.rstrip("%")) / 100 if alpha else parsed.a
    return _blend(Color(parsed.r, parsed.g, parsed.b).hex6, base, opacity)


def _blend(top: str, base: str, opacity: float) -> str:
    """``top`` at ``opacity`` over ``base``."""
    return Color.parse(base).blend(Color.parse(top), opacity).hex6
