"""The keys of an env's own actions, named from the env's own action names.

Arrows move by direction (whatever number the env gives that direction), digits take an action by
its number, and Taxi adds ``p`` and ``d`` for pickup and dropoff. FrozenLake's 0 is "left", not
Taxi's "south": the footer, the help and the palette say what each key does in *this* env.
"""

from __future__ import annotations

from textual.binding import Binding

from taxi_tui.engine.rl.grid_map import DIRECTIONS

SPEED = Binding.Group("Speed", compact=True)
MAP = Binding.Group("Map", compact=True)

#: The map and the state editor, on every Board (the lesson's too).
MAP_KEYS = [
    Binding("v", "toggle_map", "Map", tooltip="Show or hide the policy and value map of the whole table."),
    Binding("comma", "map_passenger", "Passenger", group=MAP, key_display=",",
            tooltip="Map: the next passenger place (R, G, Y, B, in the taxi)."),
    Binding("full_stop", "map_destination", "Destination", group=MAP, key_display=".",
            tooltip="Map: the next destination (R, G, Y, B)."),
    Binding("V", "map_source", "Learned/optimal", group=MAP, key_display="V",
            tooltip="Map: the learned table, the exact optimum, or the learned one with * where they differ."),
    Binding("e", "edit_state", "Edit state",
            tooltip="State editor: arrows move the taxi, p and d choose passenger and destination, enter goes."),
    Binding("enter", "edit_apply", "Put it there", show=False, tooltip="State editor: go to the state shown."),
    Binding("escape", "edit_cancel", "Leave editor", show=False, tooltip="Leave the state editor."),
]

#: The map editor, on a FrozenLake board whose screen can be made again on the drawn map.
DRAW_MAP_KEY = Binding("W", "draw_map", "Draw map", show=False,
                       tooltip="Draw the lake (arrows, s f h g, or clicks), from this map or an empty one up to "
                               "12 x 12; enter makes it the env.")

#: Every Board's own keys, after the env's and before ``n`` and ``b`` (the footer's order).
BOARD_KEYS = [
    Binding("space", "toggle_play", "Play", tooltip="Start or pause playback."),
    Binding("plus,equals_sign", "faster", "Faster", group=SPEED, key_display="+",
            tooltip="Play faster (up to 1000 steps per second)."),
    Binding("minus", "slower", "Slower", group=SPEED, key_display="-",
            tooltip="Play slower (down to 1 step per second)."),
    *MAP_KEYS,
]

MOVE = Binding.Group("Move")
ACTION = Binding.Group("Action", compact=True)
ARROWS = {"south": "down", "north": "up", "east": "right", "west": "left"}
#: What a move costs, per env family, for the tooltips.
MOVE_NOTES = {
    "taxi": "a wall costs -1 and the taxi stays where it is",
    "frozenlake": "on slippery ice you may slide to either side instead",
    "cliffwalking": "each step costs -1; stepping onto the cliff costs -100 and sends you back to the start",
}
SPECIAL = {"pickup": ("p", "Pick", "Pick the passenger up (action {n}); -10 if not possible."),
           "dropoff": ("d", "Drop", "Drop the passenger off (action {n}); -10 if not possible.")}


def direction_action(names: tuple[str, ...], direction: str) -> int | None:
    """The number of the action that moves in ``direction`` (south, north, east, west), if any."""
    return next((i for i, name in enumerate(names) if DIRECTIONS.get(name) == direction), None)


def action_bindings(names: tuple[str, ...], family: str) -> list[Binding]:
    """The bindings of ``names`` (the env's actions, by number) for the drive screen."""
    note = MOVE_NOTES.get(family, "")
    bindings = []
    for direction, key in ARROWS.items():
        n = direction_action(names, direction)
        if n is not None:
            bindings.append(Binding(key, f"move('{direction}')", names[n].capitalize(), group=MOVE,
                                    tooltip=f"Move {names[n]}: action {n}" + (f" ({note})." if note else ".")))
    for n, name in enumerate(names):
        if name in SPECIAL:
            key, label, tip = SPECIAL[name]
            bindings.append(Binding(key, name, label, tooltip=tip.format(n=n)))
    for n, name in enumerate(names[:10]):
        bindings.append(Binding(str(n), f"take({n})", f"Action {n}", group=ACTION,
                                tooltip=f"Take action {n}: {name}, by the env's own numbering."))
    return bindings
