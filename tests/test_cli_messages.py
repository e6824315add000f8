"""What the command line says to a newcomer: one-line usage errors that name the parameter, its
unit and its range (before anything is built or simulated), help text for every option, a
model's parameters in ``mbs run MODEL --help``, and key figures with units."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from mbs.app.cli import build_parser, print_figures
from mbs.app.usage import UsageError, check_setting, format_figure
from mbs.base.parameters import NON_NEGATIVE, POSITIVE, at_least
from mbs.models import rotor_column


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


# (command line, words the one-line error must hold); "{out}" is a directory that a run would
# create, "{summary}" a run's summary.json.
BAD = [
    (["run", "rotor_column", "--set", "tau=nan"], ["tau", "finite"]),
    (["run", "rotor_column", "--set", "c1=inf"], ["c1", "finite", "≥ 0 N/m"]),
    (["run", "rotor_column", "--set", "tau=abc"], ["tau", "needs a number, got 'abc'"]),
    (["run", "rotor_column", "--set", "e=abc"], ["e", "needs a number in m, got 'abc'"]),
    (["run", "rotor_column", "--set", "m2=-5"], ["m2", "> 0 kg", "-5"]),
    (["run", "wind_turbine", "--set", "blades=2.5"], ["blades", "integer ≥ 0", "2.5"]),
    (["run", "wind_turbine", "--set", "tower_elements=0"], ["tower_elements", "integer ≥ 1"]),
    (["run", "wind_turbine", "--set", "lock_rotor=0.5"], ["lock_rotor", "0 or 1"]),
    (["run", "rotating_beam", "--set", "stiffening=0.5"], ["stiffening", "0 or 1"]),
    (["run", "rotating_beam", "--set", "n_elements=nan"], ["n_elements", "integer"]),
    (["analytic", "rotor_column", "--set", "L=30"],
     ["unknown parameter 'L'", "fixed paper data", "not a parameter"]),
    (["analytic", "rotor_column", "--set", "tau=-1"], ["tau", "> 0"]),
    (["analytic", "rotor_column", "--set", "c1=nan"], ["c1", "finite", "> 0 N/m"]),
    (["analytic", "rotor_column", "--set", "k_d=0", "--set", "k_c=0"],
     ["analytical model", "rotor_column"]),
    (["view", "{summary}"], ["summary.json", "run directory", "result.npz"]),
    (["run", "no_such_model"], ["no_such_model", "Valid models: "]),
    (["run", "rotor_column", "--scenario", "walk"], ["walk", "Valid scenarios: runup"]),
    (["run", "rotor_column", "--set", "mass=3"], ["unknown parameter 'mass'",
                                                  "Valid parameters: m1"]),
    (["sweep", "rotor_column", "--grid", "tua=1,2"], ["tua"]),
]


@pytest.mark.parametrize("argv, words", BAD, ids=[" ".join(a[:4]) for a, _ in BAD])
def test_bad_command_lines_say_what_is_wrong_in_one_line(argv, words, tmp_path):
    summary = tmp_path / "run" / "summary.json"
    summary.parent.mkdir()
    summary.write_text("{}", encoding="utf-8")
    out = tmp_path / "out"
    argv = [a.replace("{summary}", str(summary)) for a in argv]
    if argv[0] in ("run", "sweep"):
        argv += ["--out", str(out), "--no-progress"]
    p = run_cli(*argv, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert "(-)" not in lines[0]
    assert not out.exists()  # refused before anything ran


def _without_help(text: str) -> list[str]:
    """The argument entries of an argparse help text that have no help after them."""
    lines = text.splitlines()
    bad = []
    section = False
    for i, line in enumerate(lines):
        if line in ("options:", "positional arguments:"):
            section = True
            continue
        if not line.strip() or not line.startswith(" "):
            section = False
        if not section or not re.match(r"  \S", line):
            continue
        has_text = len(re.split(r"\s{2,}", line.strip(), maxsplit=1)) == 2
        follows = i + 1 < len(lines) and re.match(r" {6,}\S", lines[i + 1]) is not None
        if not (has_text or follows):
            bad.append(line.strip())
    return bad


@pytest.mark.parametrize("command", ["run", "analytic", "view", "sweep", "models"])
def test_every_option_has_help(command, capsys):
    with pytest.raises(SystemExit) as stop:
        build_parser().parse_args([command, "--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    assert "options:" in text
    assert _without_help(text) == []
    if command != "models":
        assert "(default" in text


def test_the_help_check_finds_an_option_without_help():
    text = "options:\n  -h, --help  show this help\n  --bare\n  --long-one X\n        its help\n"
    assert _without_help(text) == ["--bare"]


def test_run_help_points_to_models_and_gives_units():
    p = run_cli("run", "--help")
    assert p.returncode == 0
    assert "mbs models" in p.stdout
    assert "--t-end T" in p.stdout and "[s] (default: the scenario's t_end)" in p.stdout
    top = run_cli("--help")
    assert top.returncode == 0 and "mbs models" in top.stdout


@pytest.mark.parametrize("command", ["run", "analytic"])
def test_model_help_lists_parameters_and_scenarios(command):
    p = run_cli(command, "rotor_column", "--help")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    tau = [line for line in lines if re.match(r"\s+tau\s+1\.7\s", line)]
    assert len(tau) == 1 and "drive level" in tau[0]
    assert any(re.match(r"\s+m2\s+1600 kg\s+rotor mass \[> 0\]", line) for line in lines)
    # the analytical model needs positive dampers, the engine model only non-negative ones
    b1 = next(line for line in lines if re.match(r"\s+b1\s", line))
    assert b1.endswith("[> 0]" if command == "analytic" else "[≥ 0]")
    assert any(re.match(r"\s+L\s+20 m\s+column height", line) for line in lines)
    has_scenarios = any(re.match(r"\s+earthquake\s+t_end = 20 s", line) for line in lines)
    assert has_scenarios == (command == "run")


def test_model_help_of_wind_turbine_marks_integers_and_flags():
    p = run_cli("run", "--scenario", "runup", "wind_turbine", "-h")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    blades = next(line for line in lines if re.match(r"\s+blades\s", line))
    assert blades.endswith("0: the rotor is a rigid disc [integer ≥ 0]")
    at = next(i for i, line in enumerate(lines) if re.match(r"\s+lock_rotor\s", line))
    assert " ".join(lines[at:at + 2]).split()[-2:] == ["[flag", "0/1]"]


def test_analytic_separates_parameters_from_paper_data():
    p = run_cli("analytic", "rotor_column", "--set", "tau=2")
    assert p.returncode == 0, p.stderr
    settable = next(line for line in p.stdout.splitlines() if "parameters (--set" in line)
    fixed = next(line for line in p.stdout.splitlines() if "paper data (fixed" in line)
    assert "tau=2" in settable and "L=" not in settable and "M0_per_tau" not in settable
    assert "L=20 m" in fixed and "M0_per_tau=300 N·m" in fixed and " tau=" not in fixed


# ------------------------------------------------------------------------------------------
# the checks and the formats, in process


@pytest.mark.parametrize("text, default, unit, bound, value", [
    ("2", 1.7, "-", None, 2.0),
    ("on", 0, "1/0", None, 1),
    ("false", True, "-", None, False),
    ("3.0", 40, "-", at_least(1), 3),
    ("1e-3", 0.002, "m", NON_NEGATIVE, 0.001),
    (" quake.AT2 ", "", "path", None, "quake.AT2"),
])
def test_check_setting_returns_the_defaults_type(text, default, unit, bound, value):
    got = check_setting("x", text, default, unit, bound)
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("text, default, unit, bound, words", [
    ("abc", 1.7, "-", None, "parameter x needs a number, got 'abc'"),
    ("abc", 1.0, "kg", POSITIVE, "parameter x needs a number in kg, got 'abc'"),
    ("nan", 1.0, "kg", POSITIVE, "parameter x must be a finite number > 0 kg, got nan"),
    ("-inf", 1.0, "rad/s", None, "parameter x must be a finite number (in rad/s), got -inf"),
    ("0", 1.0, "kg", POSITIVE, "parameter x must be > 0 kg, got 0"),
    ("2.5", 3, "-", at_least(0), "parameter x must be an integer ≥ 0, got 2.5"),
    ("-1", 3, "-", at_least(0), "parameter x must be an integer ≥ 0, got -1"),
    ("2", 0, "1/0", None, "parameter x must be 0 or 1"),
])
def test_check_setting_names_the_parameter_unit_and_range(text, default, unit, bound, words):
    with pytest.raises(UsageError) as err:
        check_setting("x", text, default, unit, bound)
    assert words in str(err.value)


@pytest.mark.parametrize("value, unit, text", [
    (22.060921094884453, "rad/s", "22.061 rad/s"),
    (0.000323841, "m", "0.00032384 m"),
    (148662.3, "N", "148662 N"),
    (2.1e11, "Pa", "2.1e+11 Pa"),
    (None, "s", "not reached"),
    (False, "-", "no"),
    (3, "-", "3"),
    ([148662.3, 1946.04, 0.0], "N", "(148662, 1946, 0) N"),
    (float("nan"), "m", "not a number m"),
    ([[1.0]], "m", None),
])
def test_format_figure(value, unit, text):
    assert format_figure(value, unit) == text


def test_figures_print_with_units_and_absent_ones_in_words(capsys):
    print_figures(rotor_column, {"omega_final": 22.060921094884453, "time_to_pass_omega1": None,
                                 "captured": True, "unlisted": 1.23456789, "table": [[1.0]]})
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 4
    assert re.match(r"  omega_final\s+= 22\.061 rad/s\s+rotor speed", lines[0])
    assert "= not reached (Ω stays below ω1)" in lines[1]
    assert "= yes" in lines[2]
    assert lines[3].split() == ["unlisted", "=", "1.2346"]
    assert rotor_column.FIGURES.keys() >= {"omega_final", "time_to_pass_omega1", "captured"}
