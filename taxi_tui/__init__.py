"""taxi-tui: tabular Q-learning on gymnasium's Taxi, in the terminal."""

__version__ = "0.1.0"
