"""Join and teacher codes: made at random, or the teacher's own, given on the command line, in a
file or in the environment (the last two keep it out of ``ps``). The join code lets a browser in;
the teacher code, a separate one, makes its tab the presenter's."""

from __future__ import annotations

import re
import secrets

#: What a join code may be: readable off a projector, safe in an address and a cookie.
CODE = re.compile(r"[A-Za-z0-9_-]{4,64}")
#: The variable a code may be given in; the server never passes it on to the apps.
CODE_ENV_VAR = "TAXI_TUI_CODE"
#: The variable the teacher code may be given in; never passed on to the apps either.
TEACHER_ENV_VAR = "TAXI_TUI_TEACHER_CODE"


#: What a code made here is drawn from: no "-" or "_" (a code that began with "-" read as an option
#: when given back to ``serve --code``) and none of the letters and digits a projector confuses.
CODE_ALPHABET = "23456789abcdefghijkmnpqrstuvwxyz"
#: Ten of them: 50 bits, as many as the eight URL-safe characters made before.
CODE_LENGTH = 10


def new_code() -> str:
    """A join code: short enough to read off a projector, long enough not to be guessed."""
    return "".join(secrets.choice(CODE_ALPHABET) for _ in range(CODE_LENGTH))


def is_code(text: str) -> bool:
    """Whether ``text`` can be a join code (4 to 64 letters, digits, ``-`` or ``_``)."""
    return CODE.fullmatch(text) is not None
