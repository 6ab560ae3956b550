"""Views of the engine's state: the grid and the panels, fed through reactive attributes."""
