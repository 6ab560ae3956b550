"""The app's own colours, defined once as theme variables: the grid, its legend and every panel
use ``$taxi-...`` in their CSS, so a theme restyles them all and a colour changes in one place.

Textual's built-in themes do not know these variables: :func:`variables` gives their values for a
dark or a light theme, and ``taxi-high-contrast`` sets its own (for projectors and low vision).
"""

from __future__ import annotations

from textual.theme import Theme

#: Dark themes: pads as tinted tiles with bright letters, the taxi bright on black text.
DARK = {
    "taxi-pad-r": "#ff6369", "taxi-pad-r-tile": "#e5484d 30%",
    "taxi-pad-g": "#4cc38a", "taxi-pad-g-tile": "#30a46c 30%",
    "taxi-pad-y": "#f5d90a", "taxi-pad-y-tile": "#f5d90a 25%",
    "taxi-pad-b": "#849dff", "taxi-pad-b-tile": "#3e63dd 35%",
    "taxi-empty": "#f5c400", "taxi-loaded": "#2fbf5b", "taxi-ink": "#000000",
    "taxi-passenger": "#5eb1ff", "taxi-destination": "#f07cf0", "taxi-badge-ink": "#000000",
    "taxi-ice": "#8fd3ff", "taxi-ice-tile": "#8fd3ff 18%",
    "taxi-hole": "#6b8fb3", "taxi-hole-tile": "#07172b",
    "taxi-goal": "#4cc38a", "taxi-goal-tile": "#30a46c 40%",
    "taxi-cliff": "#ff6369", "taxi-cliff-tile": "#e5484d 30%",
    # The policy map's value scale, low to high (viridis, see-through so the text stays readable).
    "taxi-heat-0": "#440154 75%", "taxi-heat-1": "#3b528b 70%", "taxi-heat-2": "#21918c 65%",
    "taxi-heat-3": "#5ec962 55%", "taxi-heat-4": "#fde725 50%",
    "taxi-map-fresh": "#808080 12%", "taxi-map-end": "#000000 45%",
}

#: Light themes: deeper letters on paler tiles, so every mark keeps its contrast on white.
LIGHT = {
    **DARK,
    "taxi-pad-r": "#b4232a", "taxi-pad-r-tile": "#e5484d 28%",
    "taxi-pad-g": "#17663f", "taxi-pad-g-tile": "#30a46c 28%",
    "taxi-pad-y": "#7a6400", "taxi-pad-y-tile": "#f5d90a 45%",
    "taxi-pad-b": "#2140a8", "taxi-pad-b-tile": "#3e63dd 28%",
    "taxi-passenger": "#0b5cc2", "taxi-destination": "#a21ca2", "taxi-badge-ink": "#ffffff",
    "taxi-ice": "#1d6fa5", "taxi-ice-tile": "#8fd3ff 35%",
    "taxi-hole": "#c9dcf0", "taxi-hole-tile": "#1f3b5c",
    "taxi-goal": "#17663f", "taxi-cliff": "#b4232a",
    "taxi-heat-0": "#440154 45%", "taxi-heat-1": "#3b528b 45%", "taxi-heat-2": "#21918c 45%",
    "taxi-heat-3": "#5ec962 45%", "taxi-heat-4": "#fde725 60%",
    "taxi-map-end": "#000000 25%",
}

#: Pure colours on black: the most contrast a terminal can show.
HIGH_CONTRAST = Theme(
    name="taxi-high-contrast",
    primary="#ffff00", secondary="#00ffff", accent="#ff00ff", warning="#ffff00", error="#ff3030",
    success="#00ff00", foreground="#ffffff", background="#000000", surface="#000000", panel="#1a1a1a",
    dark=True,
    variables={
        **DARK,
        "taxi-pad-r": "#ff3030", "taxi-pad-r-tile": "#5a0000",
        "taxi-pad-g": "#00ff00", "taxi-pad-g-tile": "#004400",
        "taxi-pad-y": "#ffff00", "taxi-pad-y-tile": "#444400",
        "taxi-pad-b": "#40a0ff", "taxi-pad-b-tile": "#001a55",
        "taxi-empty": "#ffff00", "taxi-loaded": "#00ff00", "taxi-passenger": "#00ffff",
        "taxi-destination": "#ff00ff", "taxi-ice": "#ffffff", "taxi-ice-tile": "#003355",
        "taxi-hole": "#ffffff", "taxi-hole-tile": "#000000", "taxi-goal": "#00ff00", "taxi-goal-tile": "#004400",
        "taxi-cliff": "#ff3030", "taxi-cliff-tile": "#5a0000",
        "footer-key-foreground": "#ffff00",
    },
)

#: The order ``t`` cycles through.
THEMES = ("textual-dark", "textual-light", HIGH_CONTRAST.name)


def variables(dark: bool) -> dict[str, str]:
    """Default values of the app's variables for a theme that does not set them."""
    return dict(DARK if dark else LIGHT)
