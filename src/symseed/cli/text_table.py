"""A table of text cells in fixed column widths, boxed as rich draws its default table, made as
plain lines: a partitioning can have thousands of rows, which rich renders at about a
millisecond each (longer than the analysis that found them)."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

from rich.cells import cell_len


def printable(text: str) -> str:
    """``text`` as a terminal shows it in a cell: tabs expanded, control characters other than
    line breaks dropped (as rich does)."""
    if text.isprintable() or all(line.isprintable() for line in text.split("\n")):
        return text
    text = text.expandtabs()
    return "".join(c for c in text if c == "\n" or c.isprintable() or c == " ")


def wrapped(text: str, width: int, fold: bool = False) -> list[str]:
    """The lines of ``text`` (its own line breaks kept) wrapped at spaces to ``width`` terminal
    cells. A word wider than ``width`` stands alone on its line, never broken (not even a number
    at its minus sign), unless ``fold`` (titles: no line wider than ``width``)."""
    out: list[str] = []
    for line in text.split("\n"):
        if width_of(line) <= width:
            out.append(line)
            continue
        words = line.split()
        if " ".join(words) == line or not line.isascii():  # single spaces (or cells to count)
            lines = _greedy(words, width)
        else:  # textwrap keeps runs of spaces inside a line, as the table always has
            lines = textwrap.wrap(line, width=width, break_long_words=False,
                                  break_on_hyphens=False) or [""]
        out += [part for ln in lines for part in _folded(ln, width)] if fold else lines
    return out


def _greedy(words: list[str], width: int) -> list[str]:
    """Words into lines of at most ``width`` cells, each line as full as it goes (as textwrap
    fills them; a word wider than ``width`` alone on its line)."""
    lines: list[str] = []
    current: list[str] = []
    used = -1
    for w in words:
        n = width_of(w)
        if current and used + 1 + n > width:
            lines.append(" ".join(current))
            current, used = [], -1
        current.append(w)
        used += 1 + n
    if current or not lines:
        lines.append(" ".join(current))
    return lines


def _folded(line: str, width: int) -> list[str]:
    """``line`` cut into pieces of at most ``width`` cells (at least one character each)."""
    if width_of(line) <= width:
        return [line]
    pieces, current, used = [], "", 0
    for c in line:
        n = width_of(c)
        if current and used + n > width:
            pieces.append(current)
            current, used = "", 0
        current += c
        used += n
    return [*pieces, current]


def hanging(label: str, text: str, width: int) -> str:
    """``label`` then ``text`` as one paragraph (line breaks and tabs as spaces, as textwrap
    fills it) wrapped at spaces to ``width`` under itself (at least 20 cells beside the label);
    words (numbers) are never broken."""
    text = printable(text).replace("\n", " ")
    lines = wrapped(text, max(width, len(label) + 20) - len(label))
    pad = " " * len(label)
    return "\n".join((label if i == 0 else pad) + line for i, line in enumerate(lines))


def table_lines(title: str, headers: Sequence[str], rows: Sequence[Sequence[str]],
                widths: Sequence[int], right: Sequence[bool]) -> list[str]:
    """The lines of a table: ``title`` centred above it, a heavy header, one (wrapped) row per
    entry of ``rows``; each column ``widths[i]`` wide plus one space each side, its cells
    aligned right where ``right[i]``."""
    total = sum(widths) + 3 * len(widths) + 1
    lines = [" " * max((total - width_of(t)) // 2, 0) + t
             for t in wrapped(printable(title), total, fold=True)] if title else []
    lines.append("┏" + "┳".join("━" * (w + 2) for w in widths) + "┓")
    lines += _row(headers, widths, right, "┃")
    lines.append("┡" + "╇".join("━" * (w + 2) for w in widths) + "┩")
    for row in rows:
        lines += _row(row, widths, right, "│")
    lines.append("└" + "┴".join("─" * (w + 2) for w in widths) + "┘")
    return lines


def _row(cells: Sequence[str], widths: Sequence[int], right: Sequence[bool], bar: str
         ) -> list[str]:
    columns = [wrapped(printable(c), w) for c, w in zip(cells, widths)]
    height = max(len(c) for c in columns)
    out = []
    for i in range(height):
        parts = []
        for col, w, r in zip(columns, widths, right):
            text = col[i] if i < len(col) else ""
            pad = " " * max(w - width_of(text), 0)
            parts.append(f" {pad}{text} " if r else f" {text}{pad} ")
        out.append(bar + bar.join(parts) + bar)
    return out


def width_of(text: str) -> int:
    """Cells ``text`` takes on a terminal."""
    return len(text) if text.isascii() else cell_len(text)
