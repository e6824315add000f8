"""An mkdocs hook that puts sections of README.md into the pages, so the site and the README
say the same thing.

A page line ``<!-- readme: TITLE -->`` is replaced by the body of the README section whose
heading is ``TITLE`` (up to the next heading of the same or a higher level), with its headings
shifted so that the section's subheadings sit one level below the heading above the marker,
its links into ``docs/`` made relative to the site, and its links to other files of the
repository (which the site does not publish) written as their path in code;
``<!-- readme-intro: TITLE -->`` takes only the text before the section's first subheading.
A title that the README does not have stops the build with an error naming it.

mkdocs.yml loads it with ``hooks:``.
"""

from __future__ import annotations

import re
from pathlib import Path

from mkdocs.exceptions import PluginError

_MARKER = re.compile(r"^<!-- readme(-intro)?: (.+?) -->$", re.M)
_HEADING = re.compile(r"^(#{1,6}) (.*)$")
_FENCE = re.compile(r"^(```|~~~)")
_LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)")


def _link(match: re.Match) -> str:
    image, text, target = match.groups()
    if re.match(r"^([a-z]+:|#|/)", target):
        return match.group(0)
    if target.startswith("docs/"):
        return f"{image}[{text}]({target[len('docs/'):]})"
    return f"{text} (`{target}`)"


def _fenced_lines(lines: list[str]) -> set[int]:
    """Indices of the lines inside fenced code blocks, fences included."""
    out = set()
    fenced = False
    for i, line in enumerate(lines):
        if _FENCE.match(line):
            fenced = not fenced
            out.add(i)
        elif fenced:
            out.add(i)
    return out


def _headings(lines: list[str]) -> list[tuple[int, int, str]]:
    """(line index, level, title) of the Markdown headings outside fenced code."""
    code = _fenced_lines(lines)
    return [(i, len(m.group(1)), m.group(2).strip()) for i, line in enumerate(lines)
            if i not in code and (m := _HEADING.match(line))]


def readme_section(readme: str, title: str, level: int, intro: bool = False) -> str:
    """The body of the README section headed ``title``, its subheadings at ``level + 1``; only
    the text before its first subheading if ``intro``."""
    lines = readme.split("\n")
    heads = _headings(lines)
    found = [(i, lv) for i, lv, t in heads if t == title]
    if not found:
        raise PluginError(f"README.md has no section {title!r}; its sections are "
                          f"{[t for _, _, t in heads]}")
    start, own = found[0]
    end = next((i for i, lv, _ in heads if i > start and (intro or lv <= own)), len(lines))
    shift = level - own
    body = []
    sub = {i: lv for i, lv, _ in heads}
    code = _fenced_lines(lines)
    for i in range(start + 1, end):
        line = lines[i]
        if i in sub:
            line = "#" * min(6, sub[i] + shift) + line[sub[i]:]
        body.append(line if i in code else _LINK.sub(_link, line))
    return "\n".join(body).strip("\n")


def on_page_markdown(markdown: str, page: object, config: dict, files: object) -> str:
    """Replace each README marker of a page by the README section it names."""
    if not _MARKER.search(markdown):
        return markdown
    readme = (Path(config["config_file_path"]).parent / "README.md").read_text(encoding="utf-8")
    lines = markdown.split("\n")
    heads = _headings(lines)
    out = []
    for i, line in enumerate(lines):
        m = _MARKER.match(line)
        if not m:
            out.append(line)
            continue
        level = max((lv for j, lv, _ in heads if j < i), default=1)
        out.append(readme_section(readme, m.group(2), level, intro=bool(m.group(1))))
    return "\n".join(out)
