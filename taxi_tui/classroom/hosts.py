"""Which names a request may use for the classroom, and which pages may open its websocket.

A web page a student visits can point its own name at 127.0.0.1 (DNS rebinding): the browser then
talks to the classroom while believing it talks to that site, and sends ``Host: attacker.example``.
So a request is answered only when its ``Host`` is one of this machine's names or the address the
students were given; an address (not a name) cannot be rebound, so any address is a fine ``Host``.
"""

from __future__ import annotations

import ipaddress
import socket
from urllib.parse import urlsplit

#: Names every machine has for itself.
LOCAL_NAMES = ("localhost",)


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) only listens on this machine."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        try:
            return all(ipaddress.ip_address(info[4][0]).is_loopback
                       for info in socket.getaddrinfo(host, None))
        except (OSError, ValueError):
            return False


def host_name(netloc: str) -> str | None:
    """The name or address in a ``Host`` header or an origin's ``host:port`` (lower case, without a
    trailing dot); None if it does not parse."""
    if any(c in netloc for c in "@/?#\\") or not netloc.isprintable() or " " in netloc:
        return None  # a Host is a name and a port, never an address with a user or a path in it
    try:
        name = urlsplit("//" + netloc).hostname
    except ValueError:
        return None
    return name.rstrip(".") if name else None


def _is_address(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


class Names:
    """This server's names: the machine's own, the address it listens on and the one students open.

    Args:
        host: the address the server listens on (``--host``).
        port: its port.
        public_url: the address students open.
    """

    def __init__(self, host: str, port: int, public_url: str) -> None:
        public = urlsplit(public_url)
        machine = socket.gethostname().lower()
        names = {*LOCAL_NAMES, machine, machine.split(".")[0], machine.split(".")[0] + ".local",
                 host.lower(), (public.hostname or "").lower()}
        self.names = frozenset(n.rstrip(".") for n in names if n and not _is_address(n))
        default = 443 if public.scheme == "https" else 80
        #: The origins (host, port) this server's own page is loaded from.
        self.public_origin = ((public.hostname or "").lower(), public.port or default)
        self.port = port

    def accepts(self, netloc: str | None) -> bool:
        """Whether a request with this ``Host`` is for this server (one without: a client that is no
        browser, which DNS rebinding cannot make)."""
        if netloc is None:
            return True
        name = host_name(netloc)
        return name is not None and (name in self.names or _is_address(name))

    def own_page(self, origin: str | None, netloc: str | None) -> bool:
        """Whether a websocket with this ``Origin`` comes from this server's own page.

        The origin must name this server by one of its names or an address, on its port (or the
        students' address on its port): an origin is never trusted only because it equals ``Host``.
        Browsers always send ``Origin``; a client without one is no page at all.
        """
        if origin is None:
            return True
        parts = urlsplit(origin)
        try:
            port = parts.port or (443 if parts.scheme == "https" else 80)
        except ValueError:
            return False
        name = (parts.hostname or "").rstrip(".")
        if parts.scheme not in ("http", "https") or not name:
            return False
        if (name, port) == self.public_origin:
            return True
        # Another page on an address (anyone's server at 1.2.3.4 on this port number) is not this
        # one: an address counts only as the one this request was sent to.
        named = name in self.names or (_is_address(name) and name == host_name(netloc or ""))
        return named and port == self.port
