"""A table as data: built once from what the analysis returns, rendered for the console, the HTML
report and JSON by :mod:`aerokit.presentation.render`.

A row holds values (numbers, strings, None, lists), each written by its column's format; a value
may carry an emphasis (:class:`Mark`). Units live in the columns, so the console and the report
write the same headings and JSON keeps the numbers.
"""

from __future__ import annotations

from collections.abc import Callable

import attrs


@attrs.frozen
class Column:
    """One column: its name and unit (the heading is ``name (unit)``); ``key``, the name of its
    values in JSON (default: the name); ``fmt``, a format spec for numbers (applied to each element
    of a list) or a function of the value; ``text``, left-aligned; ``signed``, a difference run
    minus baseline (coloured by its sign in the report); ``shown``, where the column is shown: ``"all"``, only
    in the ``"report"`` (room for more), or only on the ``"console"`` (JSON has every column)."""

    name: str
    unit: str = ""
    key: str = ""
    fmt: str | Callable[[object], str] = ""
    text: bool = False
    signed: bool = False
    shown: str = attrs.field(default="all", validator=attrs.validators.in_(("all", "report", "console")))

    @property
    def heading(self) -> str:
        return f"{self.name} ({self.unit})" if self.unit else self.name

    @property
    def json_key(self) -> str:
        return self.key or self.name

    def write(self, value: object) -> str:
        """The value as its cell shows it: None as ``-``, NaN as ``–``, a list joined by commas."""
        if value is None:
            return "-"
        if callable(self.fmt):
            return self.fmt(value)
        if isinstance(value, (list, tuple)):
            return ", ".join(map(self.write, value))
        if isinstance(value, float) and value != value:
            return "–"
        if isinstance(value, (int, float)) and not isinstance(value, bool) and self.fmt:
            return format(value, self.fmt)
        return str(value)


#: the emphases a cell may carry
STYLES = ("bad", "warn", "ok", "strong")


@attrs.frozen
class Mark:
    """A value shown with emphasis (``style``, one of :data:`STYLES`); with a ``note``, the note is
    written after the value in that style and the value itself plainly."""

    value: object
    style: str = attrs.field(validator=attrs.validators.in_(STYLES))
    note: str = ""


def plain(value: object) -> object:
    """The value of a cell without its emphasis."""
    return value.value if isinstance(value, Mark) else value


@attrs.frozen
class Table:
    """A titled table: columns, rows of values (one per column), and notes under it."""

    title: str
    columns: tuple[Column, ...] = attrs.field(converter=tuple)
    rows: tuple[tuple, ...] = attrs.field(converter=lambda rows: tuple(map(tuple, rows)))
    notes: tuple[str, ...] = attrs.field(default=(), converter=tuple)

    def __attrs_post_init__(self):
        for row in self.rows:
            if len(row) != len(self.columns):
                raise ValueError(f"{self.title!r}: a row of {len(row)} values for {len(self.columns)} columns")
