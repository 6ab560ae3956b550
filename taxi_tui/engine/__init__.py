"""The pure engine: environments, models, agents, learning, evaluation and storage.

Nothing in this package imports textual or rich; numba is imported by ``kernel`` only, when a
bulk run starts.
"""
