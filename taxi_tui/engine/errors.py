"""The project's own errors: one line each, shown to the user as they are."""


class TaxiTuiError(Exception):
    """Base of every error meant for the user: its message is one readable line."""


class EnvError(TaxiTuiError):
    """An environment id or argument that cannot be used."""


class SaveError(TaxiTuiError):
    """A Q-table file that cannot be read or does not fit."""


class ReplayError(TaxiTuiError):
    """A replay file that cannot be read or does not fit."""
