"""The classroom in a browser: the app served by textual-serve, one app process per browser tab.

:mod:`.server` is the server, :mod:`.codes` its join codes, :mod:`.hosts` who may ask it (its names, its own page), :mod:`.sessions`
a tab's app process, :mod:`.log` its one-line, rate-limited log. Imported only by ``taxi-tui serve``
(textual-serve is the optional extra ``taxi-tui[serve]``).
"""
