"""Plain-text tables and lists that fit an 80-column terminal.

A metrics table keeps one line of values per row: its headers wrap at word boundaries (a unit in
brackets stays whole) to the width of the column's widest value or word, and a label too long for
the width that is left gets a line of its own above its values (so it stays whole, to read or grep).
"""

from __future__ import annotations

import re
import textwrap

WIDTH = 80
_NBSP = "\u00a0"  # textwrap breaks at ASCII whitespace only


def _keep_units(text: str) -> str:
    return re.sub(r"\[[^\]]*\]", lambda m: m.group(0).replace(" ", _NBSP), text)


def _wrap(text: str, width: int, indent: str = "") -> list[str]:
    lines = textwrap.wrap(_keep_units(text), max(width, 1), break_on_hyphens=False,
                          subsequent_indent=indent) or [""]
    return [line.replace(_NBSP, " ") for line in lines]


def text_table(heads: list[str], rows: list[list[str]], width: int = WIDTH, gap: int = 2) -> str:
    """The first column left-aligned, the others right-aligned, the whole at most ``width`` wide
    (unless a single word or value is wider than the room left)."""
    n = len(heads)
    widths = [0] * n
    for i in range(1, n):
        words = _keep_units(heads[i]).split()
        widths[i] = max([len(w) for w in words] + [len(r[i]) for r in rows])
    room = width - sum(widths[1:]) - gap * (n - 1)
    natural = max(len(c) for c in [heads[0]] + [r[0] for r in rows])
    widths[0] = min(natural, max(room, len(heads[0])))
    sep = " " * gap

    def lines_of(cells: list[str], bottom: bool) -> list[str]:
        wrapped = [_wrap(c, w) for c, w in zip(cells, widths)]
        height = max(len(w) for w in wrapped)
        pad = [[""] * (height - len(w)) for w in wrapped]
        wrapped = [p + w if bottom else w + p for p, w in zip(pad, wrapped)]
        return [sep.join(w[k].ljust(widths[i]) if i == 0 else w[k].rjust(widths[i])
                         for i, w in enumerate(wrapped)).rstrip() for k in range(height)]

    out = lines_of(heads, bottom=True)
    out.append(sep.join("-" * w for w in widths))
    for row in rows:
        if len(row[0]) > widths[0]:
            out += _wrap(row[0], width, "  ")  # whole on its own line(s), the values below it
            row = [""] + list(row[1:])
        out += lines_of(row, bottom=False)
    return "\n".join(out)


def _glue(text: str) -> str:
    """No line break inside "theta = 8" or between a number and its unit ("30 m/s")."""
    text = re.sub(r" = ", f"{_NBSP}={_NBSP}", text)
    text = re.sub(r"\b(Ch|Fig|eq|Eq)\. ", lambda m: m.group(1) + "." + _NBSP, text)
    return re.sub(r"(\d) (?=[A-Za-z/]{1,4}\b)", lambda m: m.group(1) + _NBSP, text)


def wrapped_list(items: list[tuple[str, str]], width: int = WIDTH, gap: int = 2) -> str:
    """``name  text`` per item, the text wrapped under itself (names wider than a third of the
    width put the text on the next lines)."""
    names = max(len(name) for name, _ in items)
    indent = names + gap if names + gap <= width // 3 + gap else 4
    out = []
    for name, text in items:
        lines = [line.replace(_NBSP, " ")
                 for line in textwrap.wrap(_glue(text), width - indent, break_on_hyphens=False)] or [""]
        if indent > 4:
            out.append(name.ljust(names) + " " * gap + lines[0])
            lines = lines[1:]
        else:
            out.append(name)
        out += [" " * indent + line for line in lines]
    return "\n".join(out)
