"""A :class:`~aerokit.presentation.table.Table` three ways: a rich table for the console, an HTML
table for the report, a dict for ``--json``. Every string from a file is escaped on the way
(:mod:`aerokit.presentation.safetext`)."""

from __future__ import annotations

from rich.table import Table as RichTable

from .safetext import escape, escape_html
from .table import Column, Mark, Table, plain

#: rich style and HTML class of each emphasis
_RICH = {"bad": "red", "warn": "yellow", "ok": "green", "strong": "bold"}
_HTML = {"bad": "bad", "warn": "warn", "ok": "ok", "strong": "strong"}


def to_rich(table: Table, **options) -> RichTable:
    """The columns the console shows, the title above (left unless ``options`` say otherwise), the notes under it; ``options`` go to
    :class:`rich.table.Table` (a box, ``expand``)."""
    cols = [i for i, c in enumerate(table.columns) if c.shown != "report"]
    options = {"title_justify": "left", "caption_justify": "left", **options}
    out = RichTable(title=escape(table.title), caption="\n".join(map(escape, table.notes)) or None, **options)
    for i in cols:
        c = table.columns[i]
        out.add_column(escape(c.heading), justify="left" if c.text else "right")
    for row in table.rows:
        out.add_row(*[_rich_cell(row[i], table.columns[i]) for i in cols])
    return out


def _rich_cell(value: object, column: Column) -> str:
    if not isinstance(value, Mark):
        return escape(column.write(value))
    style, text = _RICH[value.style], escape(column.write(value.value))
    return f"{text} [{style}]{escape(value.note)}[/]" if value.note else f"[{style}]{text}[/]"


def to_html(table: Table) -> str:
    """The columns the report shows, text left-aligned, differences coloured by sign, the notes under it as
    paragraphs; no title (the report gives each table a heading of its own)."""
    def cell(tag: str, column: Column, html: str) -> str:
        left = ' class="l"' if column.text else ""
        return f"<{tag}{left}>{html}</{tag}>"

    cols = [i for i, c in enumerate(table.columns) if c.shown != "console"]
    head = "".join(cell("th", table.columns[i], escape_html(table.columns[i].heading)) for i in cols)
    body = "".join("<tr>" + "".join(cell("td", table.columns[i], _html_cell(row[i], table.columns[i])) for i in cols)
                   + "</tr>" for row in table.rows)
    notes = "".join(f'<p class="note">{escape_html(n)}</p>' for n in table.notes)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>{notes}"


def _html_cell(value: object, column: Column) -> str:
    if isinstance(value, Mark):
        span = f'<span class="{_HTML[value.style]}">'
        text = escape_html(column.write(value.value))
        return f"{text} {span}{escape_html(value.note)}</span>" if value.note else f"{span}{text}</span>"
    text = escape_html(column.write(value))
    if column.signed and isinstance(value, (int, float)) and value == value:
        return f'<span class="{"neg" if value < 0 else "pos" if value > 0 else ""}">{text}</span>'
    return text


def to_json(table: Table) -> dict:
    """Title, columns (key, name, unit), rows as {key: value} of every column, and notes."""
    return {"title": table.title,
            "columns": [{"key": c.json_key, "name": c.name, "unit": c.unit} for c in table.columns],
            "rows": json_rows(table), "notes": list(table.notes)}


def json_rows(table: Table) -> list[dict]:
    """The rows alone, each {column key: value}, emphasis left out."""
    keys = [c.json_key for c in table.columns]
    return [{k: _json_value(plain(v)) for k, v in zip(keys, row)} for row in table.rows]


def _json_value(value: object) -> object:
    return list(value) if isinstance(value, tuple) else value
