"""``OUT/report.html``: the report's markdown as one self-contained page that works offline.

The markdown becomes HTML as the FMUs' documentation pages do (``documentation_html.markdown_to_html``:
the ``markdown`` package, TeX typeset by matplotlib's mathtext as inline SVG); every figure is embedded
as a data URI, so the page needs nothing beside it; every heading gets the anchor GitHub gives it
(``Slugs``), so report.md's links resolve alike on GitHub and in report.html.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

_HEADING = re.compile(r"(#{1,6}) +(.+?) *#* *$")
_TYPES = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}

STYLE = """
body { font: 16px/1.5 system-ui, -apple-system, "Segoe UI", sans-serif; max-width: 72em; margin: 2em auto;
       padding: 0 1em; color: #1f2328; }
h1, h2, h3, h4 { line-height: 1.25; margin-top: 1.6em; }
h2 { border-bottom: 1px solid #d0d7de; padding-bottom: .3em; }
table { border-collapse: collapse; margin: 1em 0; display: block; overflow-x: auto; font-size: 14px; }
th, td { border: 1px solid #d0d7de; padding: 4px 8px; text-align: left; vertical-align: top; }
tr:nth-child(even) td { background: #f6f8fa; }
code { background: #f6f8fa; padding: .1em .3em; border-radius: 4px; font-size: 90%; }
pre { background: #f6f8fa; padding: 1em; overflow-x: auto; }
pre code { padding: 0; background: none; }
img { max-width: 100%; }
img.eq.inline { vertical-align: middle; }
div.display { text-align: center; margin: 1em 0; }
"""


def headings(markdown: str):
    """(level, text) of the markdown's ATX headings outside code blocks, in order."""
    fenced = False
    for line in markdown.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and (m := _HEADING.match(line)):
            yield len(m[1]), m[2]


def heading_text(markdown: str) -> str:
    """A heading's text as rendered: no code ticks, emphasis, link targets or tags."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", markdown)
    text = re.sub(r"<[^>]+>", "", text)
    return re.sub(r"[`*]|(?<!\w)_|_(?!\w)", "", text)


class Slugs:
    """Heading anchors as GitHub makes them (lower case, punctuation dropped, spaces to hyphens, a
    repeated one numbered -1, -2, ...), so report.md's links work there and in report.html alike."""

    def __init__(self):
        self.seen: dict[str, int] = {}

    def __call__(self, text: str) -> str:
        slug = re.sub(r"[^\w\- ]", "", heading_text(text).strip().lower()).replace(" ", "-")
        n = self.seen.get(slug)
        self.seen[slug] = 0 if n is None else n + 1
        return slug if n is None else f"{slug}-{n + 1}"


def _embed(src: str, base: Path) -> str:
    """A relative figure as a data URI (unchanged if it is not a file under ``base``)."""
    path = base / html.unescape(src)
    kind = _TYPES.get(path.suffix.lower())
    if re.match(r"[a-z]+:", src) or kind is None or not path.is_file():
        return src
    return f"data:{kind};base64," + base64.b64encode(path.read_bytes()).decode()


def to_html(markdown: str, base: Path, title: str) -> str:
    """The whole page: the markdown's HTML, headings with their anchors, figures under ``base`` embedded."""
    from ..build.documentation import markdown_to_html

    slugs = Slugs()
    anchors = [slugs(text) for _, text in headings(markdown)]
    # the generated blocks' markers are HTML comments; alone on their lines they would make the markdown
    # package take the table after them for raw HTML
    body = markdown_to_html(re.sub(r"<!--.*?-->", "\n\n", markdown, flags=re.S))
    if len(re.findall(r"<h[1-6]>", body)) != len(anchors):
        # the markdown package saw other headings than ours (raw HTML?): name them from their own text
        slugs = Slugs()
        anchors = [slugs(html.unescape(re.sub(r"<[^>]+>", "", m[2])))
                   for m in re.finditer(r"<h([1-6])>(.*?)</h\1>", body, re.S)]
    ids = iter(anchors)
    body = re.sub(r"<h([1-6])>", lambda m: f'<h{m[1]} id="{html.escape(next(ids))}">', body)
    body = re.sub(r'(<img\b[^>]*?\bsrc=")([^"]+)(")', lambda m: m[1] + _embed(m[2], base) + m[3], body)
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>{html.escape(title)}</title>\n"
            f"<style>{STYLE}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n")


def write_html(markdown: str, path: Path, base: Path, title: str) -> Path:
    path.write_text(to_html(markdown, base, title))
    return path
