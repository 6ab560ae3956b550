"""The pure engine: environments, models, agents, learning, evaluation and storage.

Nothing in this package imports textual, rich or numba at import time.
"""

from taxi_tui.engine.errors import TaxiTuiError

__all__ = ["TaxiTuiError"]
