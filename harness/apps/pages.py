"""Generated blocks of a page: the text between ``<!-- name:begin -->`` and ``<!-- name:end -->``.

The FMU READMEs (``python -m abs_cosim.apps.readme``), the docs pages the studies and benchmarks write and
the report that labels and marks them all read and rewrite these blocks; this is the one place that
knows the markers. A block is rewritten as ``begin + "\\n" + body + end``: the body ends with its own
newline, the text around the markers stays as it was.
"""

from __future__ import annotations

import re
from pathlib import Path

#: any block: group 1 its name, group 2 its body (from just after the begin marker to the end marker)
BLOCK = re.compile(r"<!-- ([\w.+-]+):begin -->(.*?)<!-- \1:end -->", re.S)
#: a begin marker, whichever block it opens (group 1 the name)
ANY_BEGIN = re.compile(r"<!-- ([\w.+-]+):begin -->")


def markers(name: str) -> tuple[str, str]:
    """The begin and end markers of block ``name``."""
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def _split(text: str, name: str, source: str) -> tuple[str, str, str]:
    """(before the begin marker, body, after the end marker); ValueError naming both if one is missing."""
    begin, end = markers(name)
    head, found, rest = text.partition(begin)
    body, closed, tail = rest.partition(end)
    if not found or not closed:
        raise ValueError(f"{source} lacks the {begin} ... {end} block")
    return head, body, tail


def read_block(text: str, name: str, source: str = "the page") -> str:
    """The body of block ``name`` (between its markers, as written); ``source`` names the page in the error."""
    return _split(text, name, source)[1]


def replace_block(text: str, name: str, body: str, source: str = "the page", append: bool = False) -> str:
    """``text`` with block ``name`` holding ``body``. A missing block is a ValueError naming the markers
    and ``source``, unless ``append``: then the block is added at the end, after a blank line."""
    begin, end = markers(name)
    try:
        head, _, tail = _split(text, name, source)
    except ValueError:
        if not append:
            raise
        return text.rstrip() + f"\n\n{begin}\n{body}{end}\n"
    return f"{head}{begin}\n{body}{end}{tail}"


def blocks(text: str) -> dict[str, str]:
    """{name: body} of every block of ``text``."""
    return {m[1]: m[2] for m in BLOCK.finditer(text)}


def map_blocks(text: str, change) -> str:
    """``text`` with every block's body replaced by ``change(name, body)`` (markers kept)."""
    return BLOCK.sub(lambda m: f"<!-- {m[1]}:begin -->{change(m[1], m[2])}<!-- {m[1]}:end -->", text)


def write_block(page: Path, name: str, body: str, append: bool = False) -> str:
    """Rewrite block ``name`` of the file ``page`` (a missing file is an empty page when ``append``);
    the new text."""
    text = page.read_text() if page.exists() or not append else ""
    text = replace_block(text, name, body, source=str(page), append=append)
    page.write_text(text)
    return text
