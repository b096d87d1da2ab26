"""Strings from files, made safe to print: control characters shown as escapes, rich markup escaped.

A track, result or config file may hold any string: a name like ``[/oops]`` is rich markup (and
an error to render), an ANSI escape or a NUL is obeyed by the terminal, a bidirectional override
reorders what follows. Everything from a file that reaches the console goes through
:func:`escape` (inside markup) or :func:`visible` (plain text), and what reaches the HTML
report through :func:`escape_html`.
"""

from __future__ import annotations

import re
from html import escape as _escape_html

from rich.markup import escape as _escape_markup

#: C0 controls but tab and newline, DEL, C1 controls, the bidirectional marks and overrides, and
#: the invisible ones (zero-width space, joiners, word joiner, byte-order mark, soft hyphen)
_HIDDEN = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u00ad\u200b-\u200f\u202a-\u202e\u2060-\u2069\ufeff]")
#: what a one-line value may not hold either: a newline would start a line of its own
_LINE_BREAKS = re.compile("[\n\t\u2028\u2029]")


def visible(text: object) -> str:
    """``str(text)`` with each control character written as its Python escape (``\\x1b``, ``\\u202e``)."""
    return _HIDDEN.sub(lambda m: repr(m.group())[1:-1], str(text))


def escape(text: object) -> str:
    """``str(text)`` as rich markup that prints literally, control characters made visible
    (aerokit's consoles render no emoji codes such as ``:x:`` either)."""
    return _escape_markup(visible(text))


def escape_line(text: object) -> str:
    """A name as rich markup on one line: :func:`escape` with line breaks and tabs made visible too."""
    return _escape_markup(_LINE_BREAKS.sub(lambda m: repr(m.group())[1:-1], visible(text)))


def escape_html(text: object) -> str:
    """``str(text)`` as HTML that shows it literally, control characters made visible."""
    return _escape_html(visible(text))
