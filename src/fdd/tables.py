"""Tables for people and for programs: rich on a terminal, plain aligned text in a pipe, JSON
on request.

A pipe gets every cell whole: rich cuts a table to 80 columns when stdout is not a terminal,
so ``fdd faults | grep radial_offset_2p5cm`` found nothing. JSON carries the cells' values
(numbers as numbers), not their display text.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, TextIO

GAP = "  "  # between plain columns


@dataclass(frozen=True)
class Table:
    """A titled table of raw values; ``formats`` turns a column's values into display text."""

    title: str
    columns: tuple[str, ...]
    rows: Sequence[Sequence[Any]]
    formats: dict[str, Callable[[Any], str]] = field(default_factory=dict)
    right: frozenset[str] = frozenset()  # right-justified columns (numbers)
    compact: bool = False  # no box, one space between columns (rich): a wide table fits 80
    bold_last: bool = False  # the last row is a total

    def text(self) -> list[list[str]]:
        """Each row's display text."""
        show = [self.formats.get(c, _plain) for c in self.columns]
        return [[f(v) for f, v in zip(show, row, strict=True)] for row in self.rows]

    def records(self) -> list[dict[str, Any]]:
        return [dict(zip(self.columns, row, strict=True)) for row in self.rows]


def _plain(value: Any) -> str:
    return "-" if value is None else str(value)


def show(table: Table, *, as_json: bool = False, extra: dict | None = None,
         out: TextIO | None = None) -> None:  # fmt: skip
    """Print ``table`` for whoever reads stdout; ``extra`` keys join the JSON object."""
    out = out or sys.stdout
    if as_json:
        doc = {"title": table.title, "columns": list(table.columns), "rows": table.records()}
        out.write(json.dumps(doc | (extra or {}), default=str) + "\n")
    elif out.isatty():
        _rich(table, out)
    else:
        out.write(plain(table))


def plain(table: Table) -> str:
    """Aligned text, every cell whole and on one line."""
    cells = [[c.replace("\n", " ") for c in row] for row in table.text()]
    head = list(table.columns)
    widths = [max(len(x) for x in col) for col in zip(head, *cells, strict=True)]

    def line(row: list[str]) -> str:
        parts = [
            c.rjust(w) if name in table.right else c.ljust(w)
            for name, c, w in zip(table.columns, row, widths, strict=True)
        ]
        return GAP.join(parts).rstrip()

    return "\n".join([table.title, line(head), *map(line, cells)]) + "\n"


def _rich(table: Table, out: TextIO) -> None:
    from rich.console import Console
    from rich.table import Table as RichTable

    options: dict = {"title": table.title}
    if table.compact:
        options |= {"box": None, "padding": (0, 1, 0, 0), "header_style": "bold"}
    t = RichTable(**options)
    for c in table.columns:
        t.add_column(c, justify="right" if c in table.right else "left", no_wrap=table.compact)
    rows = table.text()
    for k, row in enumerate(rows):
        t.add_row(*row, style="bold" if table.bold_last and k == len(rows) - 1 else None)
    Console(file=out).print(t)
