"""Probes of a running taxi-tui from outside: its processes in /proc and a browser tab's websocket.
Used by `taxi-tui bench` and the tests; the app itself never imports them."""
