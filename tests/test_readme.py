"""The README runs as written: every fenced code block a reader would copy.

- ``python`` fences run each in a fresh interpreter, in a temporary directory of their own
  (files they write land there).
- ``bash`` fences: every line is split at ``&&`` into commands, and each command runs in a
  subprocess, all of them in one temporary directory and in README order, as a reader types
  them (``mbs view out/rotor_column/runup`` plays the result of the first block's ``mbs run``).
  Each command is one test case, named by its README line.
- Other fences (``text``, or a bare fence such as the Layout tree) are not code and are not run.

Commands run exactly as written except by the rules and skips below, each with its reason. A
shell command that is neither ``mbs ...`` nor ``python -m ...`` fails the test until it is given
a rule here. Every command that is run must exit with 0, and an ``mbs run`` must leave its
``summary.json`` and ``result.npz`` where the README says they go.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"

#: Fence languages that are code, and are run.
RUN_LANGUAGES = ("python", "bash")
#: Fence languages that are not code (text, directory trees), and are not run.
TEXT_LANGUAGES = ("", "text")

# -- commands that are not run, and why ---------------------------------------------------------
SKIP_INSTALL = ("installs the package: CI runs the install (.ci/run) in a fresh virtual "
                "environment before the tests, and this test runs in that installation")
SKIP_SUITE = "the test suite itself, which CI runs (.ci/run) and which includes this test"
SKIP_BENCHMARKS = ("the full benchmark run takes minutes and needs the optional peers (the "
                   "'peers' extra); tests/test_benchmarks.py runs its code on tiny cases")
SKIP_SCHEDULER = ("needs a dask scheduler already serving at the given address; "
                  "tests/test_sweep.py runs sweeps on a local dask cluster")

# -- commands that are run changed, and why ----------------------------------------------------
#: End time [s] of the shortened runs (RULE_SHORT).
SHORT_T_END = "2"
RULE_SHORT = (f"run with --t-end {SHORT_T_END} (replacing the README's end time): a full "
              "wind_turbine run and a sweep of 64 run-ups of 30 s take 20–35 s of wall time "
              "each; the shortened runs go through the same build, compile, integration and "
              "outputs")
RULE_VIEW = ("mbs view serves the page until Ctrl-C; it runs with --html FILE, which writes the "
             "same page and exits (tests/test_viewer.py covers the live server)")
RULE_RECORD = ("--set record=FILE names the reader's own accelerogram; the test first writes a "
               "short synthetic PEER .AT2 record under that name")

#: Tokens of shell syntax other than ``&&``, which these rules do not interpret.
SHELL_SYNTAX = {"|", "||", ";", "&", ">", ">>", "<", "2>", "2>&1"}


@dataclass(frozen=True)
class Block:
    """A fenced block of the README: its language, the README line of its opening fence, and
    its text."""

    language: str
    line: int
    text: str


@dataclass(frozen=True)
class Command:
    """One shell command of a bash block: as written, what is run (``None``: skipped), and the
    rule or skip reason applied (empty: run as written)."""

    line: int
    written: str
    argv: tuple[str, ...] | None
    note: str


def fenced_blocks(text: str) -> list[Block]:
    """Every fenced block of a Markdown text, in order."""
    blocks: list[Block] = []
    language: str | None = None
    start, body = 0, []
    for n, line in enumerate(text.splitlines(), start=1):
        if language is None:
            m = re.fullmatch(r"```(\S*)\s*", line)
            if m:
                language, start, body = m.group(1), n, []
        elif line.strip() == "```":
            blocks.append(Block(language, start, "\n".join(body) + "\n"))
            language = None
        else:
            body.append(line)
    if language is not None:
        raise ValueError(f"README.md line {start}: the fence opened here is never closed")
    return blocks


def _with_option(argv: list[str], option: str, value: str) -> list[str]:
    """``argv`` with ``option value`` replacing any value it had, or appended."""
    out: list[str] = []
    skip = False
    for token in argv:
        if skip:
            skip = False
        elif token == option:
            skip = True
        elif not token.startswith(option + "="):
            out.append(token)
    return [*out, option, value]


def _plan(tokens: list[str], line: int, written: str) -> Command:
    """The command to run for one README command (``tokens``), by the rules above."""
    head = tokens[:3]
    if tokens[0] == "pip":
        return Command(line, written, None, SKIP_INSTALL)
    if head == ["python", "-m", "pytest"]:
        return Command(line, written, None, SKIP_SUITE)
    if head == ["python", "-m", "benchmarks"]:
        return Command(line, written, None, SKIP_BENCHMARKS)
    if tokens[0] == "python" and len(tokens) > 2 and tokens[1] == "-m":
        return Command(line, written, (sys.executable, *tokens[1:]), "")
    if tokens[0] != "mbs" or len(tokens) < 2:
        raise ValueError(f"README.md line {line}: {written!r} is neither 'mbs ...' nor "
                         "'python -m ...'; give it a rule in tests/test_readme.py")
    if tokens[1] == "sweep" and any(t.split("=")[0] == "--scheduler" for t in tokens):
        return Command(line, written, None, SKIP_SCHEDULER)
    args, notes = list(tokens[1:]), []
    if args[0] == "view" and not any(t.split("=")[0] == "--html" for t in args):
        args, notes = [*args, "--html", "viewer-export.html"], [RULE_VIEW]
    if args[0] == "sweep" or args[:2] == ["run", "wind_turbine"]:
        args = _with_option(args, "--t-end", SHORT_T_END)
        notes.append(RULE_SHORT)
    if any(t.startswith("record=") for t in args):
        notes.append(RULE_RECORD)
    return Command(line, written, (*MBS, *args), "; ".join(notes))


def bash_commands(block: Block) -> list[Command]:
    """The commands of a bash block, one per ``&&``-separated part of each line."""
    commands = []
    for n, line in enumerate(block.text.splitlines(), start=block.line + 1):
        tokens = shlex.split(line, comments=True)
        if not tokens:
            continue
        odd = SHELL_SYNTAX.intersection(tokens)
        if odd:
            raise ValueError(f"README.md line {n}: shell syntax {sorted(odd)} in {line!r}; "
                             "only '&&' is understood by tests/test_readme.py")
        parts: list[list[str]] = [[]]
        for token in tokens:
            if token == "&&":
                parts.append([])
            else:
                parts[-1].append(token)
        for part in parts:
            commands.append(_plan(part, n, shlex.join(part)))
    return commands


def _mbs_command() -> tuple[str, ...]:
    """The installed ``mbs`` command of this interpreter's environment (else ``python -m mbs``,
    the same entry point)."""
    script = Path(sys.executable).with_name("mbs")
    return (str(script),) if script.is_file() else (sys.executable, "-m", "mbs")


MBS = _mbs_command()
BLOCKS = fenced_blocks(README.read_text(encoding="utf-8"))
PYTHON_BLOCKS = [b for b in BLOCKS if b.language == "python"]
COMMANDS = [c for b in BLOCKS if b.language == "bash" for c in bash_commands(b)]


def _env() -> dict[str, str]:
    return {**os.environ, "MPLBACKEND": "Agg"}


def _write_at2(path: Path) -> None:
    """A short synthetic PEER NGA record: 4 s of a decaying 1.5 Hz sine of 0.05 g, dt 0.01 s."""
    t = np.arange(400) * 0.01
    acc = 0.05 * np.sin(2 * np.pi * 1.5 * t) * np.exp(-0.5 * t)
    rows = ["  ".join(f"{a: .7E}" for a in acc[i:i + 5]) for i in range(0, acc.size, 5)]
    header = ["PEER NGA STRONG MOTION DATABASE RECORD", "synthetic record for the README test",
              "ACCELERATION TIME SERIES IN UNITS OF G", f"NPTS= {acc.size}, DT= .0100 SEC"]
    path.write_text("\n".join(header + rows) + "\n", encoding="latin-1")


def _option(argv: tuple[str, ...], option: str) -> str | None:
    """The value of ``option`` in ``argv`` (``--out DIR`` or ``--out=DIR``), else None."""
    for i, token in enumerate(argv):
        if token == option and i + 1 < len(argv):
            return argv[i + 1]
        if token.startswith(option + "="):
            return token.split("=", 1)[1]
    return None


@pytest.fixture(scope="module")
def shell_dir(tmp_path_factory) -> Path:
    """The one working directory of the README's shell commands."""
    return tmp_path_factory.mktemp("readme-shell")


def test_blocks_are_code_or_text() -> None:
    """Every fence is a language this test runs or knows to be text, and there is code."""
    unknown = [(b.line, b.language) for b in BLOCKS
               if b.language not in RUN_LANGUAGES + TEXT_LANGUAGES]
    assert not unknown, f"README.md fences of unknown language (line, language): {unknown}"
    assert len(PYTHON_BLOCKS) >= 2
    assert sum(c.argv is not None for c in COMMANDS) >= 10


def test_test_command_follows_its_marker() -> None:
    """CI runs the line two below ``<!-- test-command -->`` (after the opening fence)."""
    lines = README.read_text(encoding="utf-8").splitlines()
    i = lines.index("<!-- test-command -->")
    assert lines[i + 1] == "```bash"
    assert shlex.split(lines[i + 2])[:2] == ["pip", "install"]
    assert "python -m pytest" in lines[i + 2]
    assert lines[i + 3] == "```"


def test_parser_applies_the_rules() -> None:
    """The rules, on commands written for the purpose."""
    block = Block("bash", 10, "pip install -e . && mbs models   # list\n\n"
                              "mbs run wind_turbine --t-end 30 --set record=a.AT2\n"
                              "mbs view out/x\nmbs sweep m --grid a=1:2:2 --scheduler tcp://h:1\n")
    c = bash_commands(block)
    assert [x.line for x in c] == [11, 11, 13, 14, 15]
    assert c[0].argv is None and c[0].note == SKIP_INSTALL
    assert c[1].argv == (*MBS, "models") and c[1].note == ""
    assert c[2].argv == (*MBS, "run", "wind_turbine", "--set", "record=a.AT2", "--t-end", "2")
    assert RULE_SHORT in c[2].note and RULE_RECORD in c[2].note
    assert c[3].argv == (*MBS, "view", "out/x", "--html", "viewer-export.html")
    assert c[4].argv is None and c[4].note == SKIP_SCHEDULER
    with pytest.raises(ValueError, match="line 11: .*neither"):
        bash_commands(Block("bash", 10, "rm -rf out\n"))
    with pytest.raises(ValueError, match=r"line 11: shell syntax \['\|'\]"):
        bash_commands(Block("bash", 10, "mbs models | head\n"))
    with pytest.raises(ValueError, match="line 3: the fence opened here is never closed"):
        fenced_blocks("text\n\n```python\nimport mbs\n")


@pytest.mark.parametrize("block", PYTHON_BLOCKS, ids=lambda b: f"line{b.line}")
def test_python_block_runs(block: Block, tmp_path: Path) -> None:
    """A python block runs as written in a fresh interpreter; its tracebacks name README lines
    (the script is padded so that its line numbers are the README's)."""
    script = tmp_path / "readme_block.py"
    script.write_text("\n" * block.line + block.text, encoding="utf-8")
    p = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=_env(),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"README.md python block at line {block.line}:\n{p.stderr[-3000:]}"


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: f"line{c.line}:{c.written}")
def test_shell_command_runs(command: Command, shell_dir: Path) -> None:
    """A shell command of the README runs (by the rules above) and exits with 0."""
    if command.argv is None:
        pytest.skip(command.note)
    for token in command.argv:
        if token.startswith("record=") and not (shell_dir / token[len("record="):]).exists():
            _write_at2(shell_dir / token[len("record="):])
    p = subprocess.run(list(command.argv), cwd=shell_dir, env=_env(), capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, (f"README.md line {command.line}: {command.written}\n"
                               f"ran: {shlex.join(command.argv)}\n{p.stderr[-3000:]}")
    args = command.argv[len(MBS):] if command.argv[:len(MBS)] == MBS else ()
    if args[:1] == ("run",):
        out = _option(args, "--out")
        scenario = _option(args, "--scenario")
        if out is None and scenario is not None:
            out = f"out/{args[1]}/{scenario}"
        if out is not None:
            for name in ("summary.json", "result.npz"):
                assert (shell_dir / out / name).is_file(), f"{command.written}: no {out}/{name}"
    if args[:1] == ("view",):
        assert (shell_dir / _option(args, "--html")).is_file()
