"""A griffe extension that turns the reStructuredText markup of the docstrings into Markdown.

The docstrings of ``mbs`` are written for reading in the source and with ``help()``: they use
Sphinx roles (``:func:`beam_modes```), simple tables framed by ``====`` rules and literal blocks
introduced by ``::``. mkdocstrings renders Markdown, so before the docstrings are parsed this
extension rewrites, in each docstring's text only (the sources are not touched):

- a role ``:kind:`target``` to the code span ```target``` (``~a.b.c`` shows ``c``, and
  ``title <target>`` shows ``title``);
- a simple table to a Markdown table (a row whose first cell is empty continues the row above);
- a paragraph ending in ``::`` to one ending in ``:`` (the indented block after it is already a
  Markdown code block);
- a paragraph that follows the items of a numpy-style section (``Parameters`` over a rule of
  dashes) to a ``Notes`` section: numpy sections end only at the next section, so the parser
  would read the paragraph's lines as more items.

mkdocs.yml loads it with the ``extensions`` option of the Python handler.
"""

from __future__ import annotations

import re

from griffe import Extension, Object

_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|obj|exc|const|term):`([^`]+)`")
_BORDER = re.compile(r"^ *=+( +=+)+ *$")
_TITLED = re.compile(r"^(.*?)\s*<([^<>]+)>$")
_ITEM_SECTIONS = ("Parameters", "Other Parameters", "Attributes", "Returns", "Yields", "Raises",
                  "Warns", "Receives")
_ITEM = re.compile(r"^(\w+|[\w*.,\[\]() ]+ : .*)$")


def _role(match: re.Match) -> str:
    target = match.group(1).strip()
    titled = _TITLED.match(target)
    if titled:
        return f"`{titled.group(1)}`"
    if target.startswith("~"):
        target = target[1:].rsplit(".", 1)[-1]
    return f"`{target}`"


def _columns(border: str) -> list[int]:
    """Start positions of the columns of a table rule such as ``=====  ====``."""
    return [m.start() for m in re.finditer(r"=+", border)]


def _cells(line: str, starts: list[int]) -> list[str]:
    ends = [*starts[1:], None]
    return [line[a:b].strip() if b is not None else line[a:].strip()
            for a, b in zip(starts, ends)]


def _markdown_table(rows: list[list[str]], header: bool) -> list[str]:
    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    head = rows[0] if header else [""] * len(rows[0])
    body = rows[1:] if header else rows
    return [line(head), "|" + "---|" * len(head), *[line(r) for r in body]]


def _table_rows(block: list[str], starts: list[int]) -> list[list[str]]:
    rows: list[list[str]] = []
    for text in block:
        if not text.strip():
            continue
        cells = _cells(text, starts)
        if rows and not cells[0]:
            rows[-1] = [f"{a} {b}".strip() for a, b in zip(rows[-1], cells)]
        else:
            rows.append(cells)
    return rows


def _tables(lines: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(lines):
        if not _BORDER.match(lines[i]):
            out.append(lines[i])
            i += 1
            continue
        starts = _columns(lines[i])
        rules = [k for k in range(i + 1, len(lines)) if lines[k].strip() == lines[i].strip()]
        if not rules:
            out.append(lines[i])
            i += 1
            continue
        # A header is followed by a second rule and a body closed by a third one.
        header = len(rules) >= 2 and all(lines[k].strip() for k in range(rules[0], rules[1]))
        last = rules[1] if header else rules[0]
        block = [ln for k, ln in enumerate(lines[i + 1:last], i + 1) if k != rules[0]]
        rows = _table_rows(block, starts)
        indent = lines[i][: len(lines[i]) - len(lines[i].lstrip())]
        table = [indent + t for t in _markdown_table(rows, header)]
        if out and out[-1].strip():
            out.append("")
        out.extend(table)
        if last + 1 < len(lines) and lines[last + 1].strip():
            out.append("")
        i = last + 1
    return out


def _literal_blocks(lines: list[str]) -> list[str]:
    out = []
    for ln in lines:
        stripped = ln.rstrip()
        if stripped.endswith("::") and not stripped.endswith(":::"):
            text = stripped[:-2].rstrip()
            if text:
                out.append(text + ":")
            continue
        out.append(ln)
    return out


def _is_rule(line: str) -> bool:
    return len(line.strip()) >= 3 and set(line.strip()) == {"-"}


def _close_numpy_sections(lines: list[str]) -> list[str]:
    out: list[str] = []
    in_items = False
    for k, ln in enumerate(lines):
        nxt = lines[k + 1] if k + 1 < len(lines) else ""
        if _is_rule(nxt) and ln.strip():
            in_items = ln.strip() in _ITEM_SECTIONS
        elif (in_items and ln.strip() and not ln[0].isspace() and not lines[k - 1].strip()
              and not (nxt[:1].isspace() and nxt.strip()) and not _ITEM.match(ln)):
            out += ["Notes", "-----"]
            in_items = False
        out.append(ln)
    return out


def rst_to_markdown(text: str) -> str:
    """The Markdown rendering of a docstring written with reStructuredText markup."""
    text = _ROLE.sub(_role, text)
    lines = _close_numpy_sections(_tables(text.split("\n")))
    return "\n".join(_literal_blocks(lines))


class RstMarkup(Extension):
    """Rewrites every docstring with :func:`rst_to_markdown` once the object tree is loaded."""

    def on_object(self, *, obj: Object, **kwargs: object) -> None:
        if obj.docstring is not None:
            obj.docstring.value = rst_to_markdown(obj.docstring.value)
