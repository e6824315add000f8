"""Property tests of the accelerogram readers on untrusted input: random text and corrupted
copies of a valid PEER .AT2 file and a valid CSV file (bytes deleted, duplicated, replaced) give
either a correct read or an AccelerogramFormatError — never another exception. Every read is
bounded in size (max_bytes), and the examples are derandomized and few, so the file is
deterministic and quick."""

from __future__ import annotations

import re

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from mbs.excitation.accelerogram import (  # noqa: E402
    UNIT_FACTORS,
    Accelerogram,
    AccelerogramFormatError,
)

MAX_BYTES = 1 << 16
FUZZ = settings(derandomize=True, max_examples=500, deadline=None)

VALUES_G = [0.0025 * k * (-1) ** k for k in range(13)]
AT2_HEADER = (
    "PEER NGA STRONG MOTION DATABASE RECORD\n"
    "SYNTHETIC 1/1/2000, TEST STATION, 090\n"
    "ACCELERATION TIME SERIES IN UNITS OF G\n"
    "NPTS=   13, DT=   .0050 SEC\n"
)
AT2 = (AT2_HEADER + "".join(
    "".join(f"{x:15.7E}" for x in VALUES_G[i:i + 5]) + "\n" for i in range(0, 13, 5)
)).encode("latin-1")
CSV_ROWS = [(0.01 * k, 0.1 * np.sin(k)) for k in range(12)]
CSV = ("time_s,acc_m_s2\n" + "".join(f"{t:.2f},{a:.9e}\n" for t, a in CSV_ROWS)).encode()

_NUMBER = r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eEdD][-+]?[0-9]+)?"
_E_FIELD = r"[-+]?(?:[0-9]\.[0-9]*|\.[0-9]+)[eEdD][-+][0-9]{2}"

# bytes that make corruptions interesting: digits, signs, points, exponents, separators
_BYTES = st.one_of(st.sampled_from(list(b"0123456789.+-eEdD, \t\n\r_nNaAiIfF#xG")),
                   st.integers(0, 255))


def _corrupt(data: bytes, edits) -> bytes:
    """``data`` after the edits ``(kind, position fraction, byte)`` in order."""
    buf = bytearray(data)
    for kind, where, byte in edits:
        i = min(int(where * len(buf)), max(len(buf) - 1, 0))
        if not buf:
            buf.append(byte)
        elif kind == "delete":
            del buf[i]
        elif kind == "duplicate":
            buf[i:i] = buf[i:i + 1]
        else:
            buf[i] = byte
    return bytes(buf)


EDITS = st.lists(
    st.tuples(st.sampled_from(["delete", "duplicate", "replace"]), st.floats(0.0, 1.0),
              _BYTES),
    min_size=1, max_size=6,
)


def _lines(data: bytes) -> list[str]:
    lines = re.split(r"\r\n|\r|\n", data.decode("latin-1"))
    return lines[:-1] if lines[-1] == "" else lines


def _float(token: str) -> float:
    return float(token.replace("D", "E").replace("d", "e"))


def _check_at2(path, data: bytes) -> None:
    """The read is an AccelerogramFormatError, or NPTS values each written in the file."""
    try:
        rec = Accelerogram.from_at2(path, max_bytes=MAX_BYTES)
    except AccelerogramFormatError as exc:
        assert exc.line >= 1 and exc.path == str(path)
        return
    lines = _lines(data)
    npts = re.search(r"NPTS\s*=\s*\+?([0-9]+)|^\s*\+?([0-9]+)[\s,]", lines[3], re.IGNORECASE)
    assert npts is not None, lines[3]
    assert len(rec) == int(npts.group(1) or npts.group(2))
    assert rec.dt > 0.0 and np.isfinite(rec.dt)
    for x in (rec.a, rec.v, rec.d, rec.t):
        assert np.all(np.isfinite(x))
    written = set()
    for line in lines[4:]:
        for token in re.split(r"[\s,]+", line.strip()):
            if re.fullmatch(_NUMBER, token):
                written.add(_float(token))
            elif re.fullmatch(f"(?:{_E_FIELD})+", token):
                written.update(_float(f) for f in re.findall(_E_FIELD, token))
    written = np.array(sorted(written))
    for value in rec.a / UNIT_FACTORS[rec.units_in]:
        assert np.any(np.isclose(written, value, rtol=1e-12, atol=0.0)), value


def _check_csv(path, data: bytes) -> None:
    """The read is an AccelerogramFormatError, or exactly the numeric rows of the file."""
    try:
        rec = Accelerogram.from_text(path, max_bytes=MAX_BYTES)
    except AccelerogramFormatError as exc:
        assert exc.line >= 1 and exc.path == str(path)
        return
    rows = []
    for line in _lines(data):
        tokens = re.split(r"[\s,]+", line.strip())
        if len(tokens) >= 2 and all(re.fullmatch(_NUMBER, tok) for tok in tokens[:2]):
            rows.append((_float(tokens[0]), _float(tokens[1])))
    assert len(rec) == len(rows) >= 2
    np.testing.assert_array_equal(rec.a, [a for _, a in rows])
    assert rec.t0 == rows[0][0]
    np.testing.assert_allclose(rec.t, [t for t, _ in rows], rtol=0, atol=1.01e-3 * rec.dt)
    for x in (rec.a, rec.v, rec.d, rec.t):
        assert np.all(np.isfinite(x))


def test_the_valid_files_read_exactly(tmp_path):
    p = tmp_path / "VALID.AT2"
    p.write_bytes(AT2)
    rec = Accelerogram.from_at2(p, max_bytes=MAX_BYTES)
    np.testing.assert_allclose(rec.a, np.array(VALUES_G) * UNIT_FACTORS["g"], rtol=1e-7)
    _check_at2(p, AT2)
    q = tmp_path / "valid.csv"
    q.write_bytes(CSV)
    rec = Accelerogram.from_text(q, max_bytes=MAX_BYTES)
    assert len(rec) == 12 and rec.dt == pytest.approx(0.01, rel=1e-12)
    _check_csv(q, CSV)


@FUZZ
@given(edits=EDITS)
def test_corrupted_at2_reads_correctly_or_is_refused(tmp_path_factory, edits):
    data = _corrupt(AT2, edits)
    path = tmp_path_factory.mktemp("at2") / "REC.AT2"
    path.write_bytes(data)
    _check_at2(path, data)


@FUZZ
@given(edits=EDITS)
def test_corrupted_csv_reads_correctly_or_is_refused(tmp_path_factory, edits):
    data = _corrupt(CSV, edits)
    path = tmp_path_factory.mktemp("csv") / "rec.csv"
    path.write_bytes(data)
    _check_csv(path, data)


@FUZZ
@given(
    body=st.text(st.sampled_from(list("0123456789.+-eEdD ,\n\t_naif#xGNPTS=")), max_size=300)
    | st.binary(max_size=300).map(lambda b: b.decode("latin-1")),
    with_header=st.booleans(),
)
def test_random_text_reads_correctly_or_is_refused(tmp_path_factory, body, with_header):
    text = (AT2_HEADER if with_header else "") + body
    data = text.encode("latin-1")
    folder = tmp_path_factory.mktemp("text")
    at2, csv = folder / "R.AT2", folder / "r.csv"
    at2.write_bytes(data)
    csv.write_bytes(data)
    _check_at2(at2, data)
    _check_csv(csv, data)
