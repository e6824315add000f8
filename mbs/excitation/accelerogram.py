"""Accelerograms and the consistent prescribed ground motion they define.

An :class:`Accelerogram` is a uniformly sampled ground acceleration ``a_k`` [m/s²] at times
``t_k = t0 + k·dt`` [s]. Between samples the acceleration is taken as *piecewise linear*, and the
velocity and displacement are its exact integrals, so that on ``[t_k, t_k+1]`` with
``s = t − t_k``, ``h = t_k+1 − t_k`` and ``m = (a_k+1 − a_k)/h``::

    a(s) = a_k + m·s
    v(s) = v_k + a_k·s + m·s²/2
    d(s) = d_k + v_k·s + a_k·s²/2 + m·s³/6

with ``v_0 = d_0 = 0`` (the ground starts at rest) and the node values following from ``s = h``::

    v_k+1 = v_k + h·(a_k + a_k+1)/2
    d_k+1 = d_k + h·v_k + h²·(2·a_k + a_k+1)/6

This is the *consistent* interpolation: at any time ``d' = v`` and ``v' = a`` hold exactly, so a
prescribed coordinate driven by ``(d, v, a)`` satisfies its own kinematics, whatever the step of
the integrator that samples it. Outside the record the ground moves with zero acceleration:

* before ``t_0``: ``a = 0``, ``v = v_0``, ``d = d_0 + v_0·(t − t_0)`` (rest, since ``v_0 = 0``);
* after the last sample ``t_N``: ``a = 0``, ``v = v_N``, ``d = d_N + v_N·(t − t_N)``, i.e. the
  ground keeps its final velocity. A record whose final velocity is not zero therefore drifts;
  :meth:`Accelerogram.baseline_corrected` removes that drift.

The acceleration jumps to zero at ``t_N`` unless ``a_N = 0`` (the paper's cosine law ends with
such a jump, because the law itself stops at 5 s); velocity and displacement stay continuous.

For numba kernels, :meth:`Accelerogram.table` gives the contiguous arrays
``(t_k, a_k, v_k, d_k)`` and :func:`sample_motion` evaluates the same polynomials at a time ``t``;
:func:`motion_reference` is its numpy twin (the test oracle) and backs
:meth:`Accelerogram.motion`.

References
----------
* Jivkov, V., Zahariev, E. (2016), seed paper: ground law ``q̈1 = 0.2·G·π·cos(π·t)`` for 5 s.
* Boore, D. M. (2001), "Effect of baseline corrections on displacements and response spectra
  for several recordings of the 1999 Chi-Chi, Taiwan, earthquake", BSSA 91(5), 1199–1211
  (polynomial fit to velocity, its derivative removed from acceleration).
* Arias, A. (1970), "A measure of earthquake intensity", in *Seismic Design for Nuclear Power
  Plants*, MIT Press, 438–483.
* Trifunac, M. D., Brady, A. G. (1975), "A study on the duration of strong earthquake ground
  motion", BSSA 65(3), 581–626 (significant duration D5–95).
* Bolt, B. A. (1973), "Duration of strong ground motion", Proc. 5th WCEE (bracketed duration).
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..base.errors import ModelError
from ..core.motion import motion_reference, piecewise_linear_integrals
from .record_files import (
    MAX_RECORD_BYTES,
    STANDARD_GRAVITY,
    UNIT_FACTORS,
    AccelerogramFormatError,
    read_at2,
    read_text,
    units_factor,
)

__all__ = [
    "STANDARD_GRAVITY",
    "PAPER_G",
    "UNIT_FACTORS",
    "AccelerogramFormatError",
    "Accelerogram",
    "GroundMotion",
    "read_record",
]

#: The gravity constant of the seed paper, G = 9.81 m/s², used by the paper's cosine law.
PAPER_G = 9.81


# --------------------------------------------------------------------------------------------
# the accelerogram
# --------------------------------------------------------------------------------------------


class Accelerogram:
    """A uniformly sampled ground acceleration and its consistent velocity and displacement.

    Parameters
    ----------
    a : array_like, shape (n,)
        Ground acceleration samples [m/s²], n ≥ 2, all finite.
    dt : float
        Sampling interval [s], > 0.
    t0 : float
        Time of the first sample [s].
    name : str
        A label (event, station, component).
    units_in : str
        The units the source used (``"g"``, ``"m/s2"``, ...); informative only, ``a`` is SI.

    Attributes ``t`` [s], ``a`` [m/s²], ``v`` [m/s], ``d`` [m] are read-only node arrays; see the
    module docstring for the interpolation between and beyond them. Instances are immutable:
    methods that change the record return a new one.
    """

    __slots__ = ("_a", "_v", "_d", "_t", "_dt", "_t0", "_name", "_units_in")

    def __init__(
        self,
        a: ArrayLike,
        dt: float,
        t0: float = 0.0,
        name: str = "",
        units_in: str = "m/s2",
    ):
        arr = np.array(a, dtype=np.float64)
        if arr.ndim != 1:
            raise ValueError(f"Accelerogram: a must be 1-dimensional; got shape {arr.shape}")
        if arr.size < 2:
            raise ValueError(f"Accelerogram: a needs at least 2 samples; got {arr.size}")
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise ValueError(
                f"Accelerogram: a must be finite; sample {bad[0]} is {float(arr[bad[0]])!r}"
            )
        dt = float(dt)
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"Accelerogram: dt must be a finite time step > 0 s; got {dt!r}")
        t0 = float(t0)
        if not np.isfinite(t0):
            raise ValueError(f"Accelerogram: t0 must be finite; got {t0!r}")
        with np.errstate(over="ignore", invalid="ignore"):
            v, d = piecewise_linear_integrals(arr, dt)
            t = t0 + dt * np.arange(arr.size, dtype=np.float64)
        bad = np.flatnonzero(~(np.isfinite(v) & np.isfinite(d) & np.isfinite(t)))
        if bad.size:
            raise ValueError(
                f"Accelerogram: the time, velocity or displacement overflows at sample "
                f"{bad[0]} (dt = {dt!r} s); dt or a is out of range"
            )
        for x in (arr, v, d, t):
            x.flags.writeable = False
        self._a, self._v, self._d, self._t = arr, v, d, t
        self._dt, self._t0 = dt, t0
        self._name, self._units_in = str(name), str(units_in)

    # ---- constructors ----------------------------------------------------------------------

    @classmethod
    def from_array(
        cls,
        a: ArrayLike,
        dt: float,
        units: str = "m/s2",
        t0: float = 0.0,
        name: str = "",
    ) -> Accelerogram:
        """A record from samples ``a`` in ``units`` (``"m/s2"``, ``"g"``, ``"cm/s2"``/``"gal"``).

        ``dt`` [s] is the sampling interval, ``t0`` [s] the time of the first sample. A record in
        g is converted with the standard gravity 9.80665 m/s².
        """
        factor = units_factor(units, "Accelerogram.from_array")
        return cls(np.asarray(a, dtype=np.float64) * factor, dt, t0, name, units)

    @classmethod
    def from_at2(
        cls, path: str | Path, strict: bool = True, max_bytes: int = MAX_RECORD_BYTES
    ) -> Accelerogram:
        """Read a PEER NGA ``.AT2`` acceleration file (values in g, converted to m/s²).

        Header line 3 gives the units; ``G`` is the PEER standard, ``CM/S/S`` and ``M/S/S`` are
        also understood.

        The format: four header lines — (1) title, (2) event, date, station, component (taken as
        the record's name), (3) ``ACCELERATION TIME SERIES IN UNITS OF G``, (4) the number of
        points and the time step, either as ``NPTS=  nnnn, DT=   .0050 SEC`` or in the older
        whitespace-separated form ``  nnnn   .0050   NPTS, DT`` — then the values, several per
        line, read left to right. Fortran E fields that run together without a separating blank
        (``1.2E-03-4.5E-03``, ``0.0000000E+002.5052163E-03``: a point, an exponent sign and two
        exponent digits per field) and ``D`` exponents are accepted. NPTS must be an integer,
        DT [s] finite and > 0, and the record and its integrated motion finite.

        The count of values must equal NPTS; with ``strict=False`` values beyond NPTS (padding)
        are ignored, a shortfall is still an error. At most ``max_bytes`` bytes are read. Any
        breach raises :class:`AccelerogramFormatError` naming the file, the line and the field
        (the rules in :mod:`mbs.excitation.record_files`).
        """
        a, dt, name, units = read_at2(path, strict, max_bytes)
        return cls(a, dt, 0.0, name, units)

    @classmethod
    def from_text(
        cls,
        path: str | Path,
        units: str = "m/s2",
        delimiter: str | None = None,
        columns: tuple[int, int] = (0, 1),
        time_tol: float = 1e-3,
        resample_dt: float | None = None,
        name: str | None = None,
        max_bytes: int = MAX_RECORD_BYTES,
    ) -> Accelerogram:
        """Read a two-column text or CSV file of time [s] and acceleration [``units``].

        ``delimiter=None`` splits on blanks and commas; otherwise on the given string. One
        header line is allowed: the first non-comment line, if none of its fields looks like a
        number (a row of numbers, ``nan`` included, is data and a ``nan`` in it an error); lines
        starting with ``#`` and blank lines are skipped. ``columns`` picks the time and
        acceleration columns (0-based). Times must increase strictly.

        The step must be uniform: the largest deviation of a time from ``t_0 + k·dt`` (with
        ``dt = (t_N − t_0)/N``) must not exceed ``time_tol·dt``, else an
        :class:`AccelerogramFormatError` names the worst line. With ``resample_dt`` [s] the
        acceleration is instead interpolated linearly (the interpretation used throughout) onto
        ``t_0 + k·resample_dt`` for all such times ``≤ t_N``. At most ``max_bytes`` bytes are
        read; every breach of the format names the file, the line and the column.
        """
        a, dt, t0 = read_text(path, units, delimiter, columns, time_tol, resample_dt, max_bytes)
        return cls(a, dt, t0, Path(path).stem if name is None else name, units)

    @classmethod
    def paper_cosine(
        cls,
        amplitude_g: float = 0.2,
        duration: float = 5.0,
        start: float = 0.0,
        dt: float = 0.005,
        g: float = PAPER_G,
    ) -> Accelerogram:
        """The seed paper's law ``q̈ = amplitude_g·G·π·cos(π·(t − start))`` for ``duration``.

        Sampled at ``t_k = start + k·dt``, ``k = 0..N`` with ``N = duration/dt`` (which must be
        an integer); zero after the end by the tail convention. With the defaults (0.2, 5 s,
        G = 9.81 m/s²) the exact ground velocity is ``0.2·G·sin(π t)`` [m/s], the displacement
        ``0.2·G·(1 − cos π t)/π`` [m], ending at rest at ``0.4·G/π ≈ 1.249 m``.
        """
        duration, dt = float(duration), float(dt)
        if not (np.isfinite(duration) and duration > 0.0):
            raise ValueError(f"paper_cosine: duration must be > 0 s; got {duration!r}")
        if not (np.isfinite(dt) and 0.0 < dt <= duration):
            raise ValueError(f"paper_cosine: dt must be in (0, duration] s; got {dt!r}")
        n = int(round(duration / dt))
        if abs(n * dt - duration) > 1e-9 * duration:
            raise ValueError(
                f"paper_cosine: duration/dt must be an integer; got duration={duration!r} s, "
                f"dt={dt!r} s (ratio {duration / dt!r})"
            )
        tau = dt * np.arange(n + 1)
        a = float(amplitude_g) * float(g) * np.pi * np.cos(np.pi * tau)
        return cls(a, dt, start, f"paper cosine {amplitude_g:g} G, {duration:g} s", "m/s2")

    # ---- attributes ------------------------------------------------------------------------

    @property
    def t(self) -> np.ndarray:
        """Sample times [s]."""
        return self._t

    @property
    def a(self) -> np.ndarray:
        """Acceleration samples [m/s²]."""
        return self._a

    @property
    def v(self) -> np.ndarray:
        """Velocity at the samples [m/s] (exact integral of the piecewise-linear ``a``)."""
        return self._v

    @property
    def d(self) -> np.ndarray:
        """Displacement at the samples [m] (exact double integral)."""
        return self._d

    @property
    def dt(self) -> float:
        """Sampling interval [s]."""
        return self._dt

    @property
    def t0(self) -> float:
        """Time of the first sample [s]."""
        return self._t0

    @property
    def t_end(self) -> float:
        """Time of the last sample [s]."""
        return float(self._t[-1])

    @property
    def duration(self) -> float:
        """Record length ``t_end − t0`` [s]."""
        return float(self._t[-1] - self._t[0])

    @property
    def name(self) -> str:
        return self._name

    @property
    def units_in(self) -> str:
        """Units of the source the record was read from."""
        return self._units_in

    def __len__(self) -> int:
        return int(self._a.size)

    def __repr__(self) -> str:
        return (
            f"Accelerogram(name={self._name!r}, n={self._a.size}, dt={self._dt!r} s, "
            f"t0={self._t0!r} s, units_in={self._units_in!r})"
        )

    # ---- evaluation ------------------------------------------------------------------------

    def table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Contiguous writable float64 copies ``(t_k [s], a_k [m/s²], v_k [m/s], d_k [m])``."""
        return tuple(np.ascontiguousarray(x, dtype=np.float64).copy()
                     for x in (self._t, self._a, self._v, self._d))

    def motion(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(d [m], v [m/s], a [m/s²])`` at time(s) ``t`` [s], with the shape of ``t``.

        The numpy reference of :func:`sample_motion` (identical arithmetic).
        """
        return motion_reference(self._t, self._a, self._v, self._d, t)

    # ---- derived records -------------------------------------------------------------------

    def shifted(self, t_start: float) -> Accelerogram:
        """The same record with its first sample at ``t_start`` [s] (rest before it)."""
        return Accelerogram(self._a, self._dt, t_start, self._name, self._units_in)

    def scaled(self, factor: float) -> Accelerogram:
        """The record with every acceleration multiplied by ``factor`` [-]."""
        return Accelerogram(self._a * float(factor), self._dt, self._t0, self._name,
                            self._units_in)

    def baseline_corrected(self, order: int = 2, fit: str = "velocity") -> Accelerogram:
        """The record after the polynomial baseline correction of strong-motion processing.

        Procedure (exactly), with ``τ = t − t0``:

        1. Integrate the record as above (from rest) to node velocities ``v_k`` and
           displacements ``d_k``.
        2. ``fit="velocity"`` (``order`` 1–3): fit by linear least squares over all nodes
           ``p(τ) = Σ_{j=1..order} c_j·τ^j`` to ``v_k``; ``fit="displacement"`` (``order``
           2–3): fit ``p(τ) = Σ_{j=2..order} c_j·τ^j`` to ``d_k``. The fit has no constant (and,
           for displacement, no linear) term, so that the corrected record still starts at rest
           — the constrained fit of Boore (2001).
        3. Subtract from the acceleration samples the matching derivative, ``p'(τ_k)`` for a
           velocity fit, ``p''(τ_k)`` for a displacement fit, and integrate again. The corrected
           velocity (displacement) is then ``v − p`` (``d − p``), the least-squares residual,
           exactly at the nodes when ``p'`` (``p''``) is at most linear — that is, except for a
           third-order velocity fit, whose quadratic ``p'`` is interpolated linearly between
           samples.

        A velocity fit of order n (or a displacement fit of order n+1) removes any polynomial
        acceleration drift of degree n−1 (an offset for n = 1, offset and linear trend for
        n = 2); the corrected record ends with a small velocity, so the ground no longer runs
        away after it. The correction is linear in the record.
        """
        if fit not in ("velocity", "displacement"):
            raise ValueError(
                f"baseline_corrected: fit must be 'velocity' or 'displacement'; got {fit!r}"
            )
        lo = 1 if fit == "velocity" else 2
        if not isinstance(order, (int, np.integer)) or not lo <= order <= 3:
            raise ValueError(
                f"baseline_corrected: order must be an integer in {lo}..3 for fit={fit!r}; "
                f"got {order!r}"
            )
        if self._a.size < order + 1:
            raise ValueError(
                f"baseline_corrected: order {order} needs at least {order + 1} samples; "
                f"the record has {self._a.size}"
            )
        T = self.duration
        x = (self._t - self._t0) / T  # scaled time in [0, 1] for a well-conditioned fit
        j = np.arange(lo, order + 1, dtype=np.float64)  # powers in the fit
        basis = x[:, None] ** j[None, :]
        target = self._v if fit == "velocity" else self._d
        c, *_ = np.linalg.lstsq(basis, target, rcond=None)
        if fit == "velocity":
            # p'(τ) = Σ j c_j x^(j−1) / T
            drift = (x[:, None] ** (j - 1.0)[None, :]) @ (j * c) / T
        else:
            # p''(τ) = Σ j (j−1) c_j x^(j−2) / T²
            drift = (x[:, None] ** (j - 2.0)[None, :]) @ (j * (j - 1.0) * c) / (T * T)
        return Accelerogram(self._a - drift, self._dt, self._t0, self._name, self._units_in)

    # ---- measures --------------------------------------------------------------------------

    def arias_cumulative(self, g: float = STANDARD_GRAVITY) -> np.ndarray:
        """Cumulative Arias intensity ``π/(2g)·∫_{t0}^{t_k} a² dt`` [m/s] at the nodes."""
        a0, a1 = self._a[:-1], self._a[1:]
        seg = self._dt * (a0 * a0 + a0 * a1 + a1 * a1) / 3.0
        out = np.zeros_like(self._a)
        out[1:] = np.cumsum(seg)
        return np.pi / (2.0 * g) * out

    def measures(
        self, threshold: float | None = None, g: float = STANDARD_GRAVITY
    ) -> dict[str, float]:
        """Intensity and duration measures of the consistent (piecewise-linear) record.

        Keys and units:

        * ``pga_m_s2``, ``pgv_m_s``, ``pgd_m``: peak absolute acceleration [m/s²], velocity
          [m/s], displacement [m] over ``[t0, t_end]``, exact for the piecewise polynomials
          (extrema between samples included);
        * ``arias_m_s``: Arias intensity ``I_a = π/(2g)·∫ a² dt`` [m/s];
        * ``t5_s``, ``t95_s``, ``d5_95_s``: times [s] at which the cumulative intensity reaches
          5 % and 95 % of ``I_a`` (first reached) and the significant duration between them;
        * ``bracketed_start_s``, ``bracketed_end_s``, ``bracketed_s``: first and last time [s]
          that ``|a|`` reaches ``threshold`` (default 0.05·g) [m/s²] and the bracketed duration;
          both times are NaN and the duration 0 if the threshold is never reached;
        * ``threshold_m_s2``: the threshold used [m/s²].

        ``g`` [m/s²] enters the Arias intensity and the default threshold.
        """
        g = float(g)
        if not (np.isfinite(g) and g > 0.0):
            raise ValueError(f"measures: g must be > 0 m/s²; got {g!r}")
        thr = 0.05 * g if threshold is None else float(threshold)
        if not (np.isfinite(thr) and thr > 0.0):
            raise ValueError(f"measures: threshold must be > 0 m/s²; got {threshold!r}")
        out: dict[str, float] = {}
        out["pga_m_s2"] = float(np.max(np.abs(self._a)))
        out["pgv_m_s"], out["pgd_m"] = self._peak_v_d()
        cum = self.arias_cumulative(g)
        ia = float(cum[-1])
        out["arias_m_s"] = ia
        if ia > 0.0:
            t5 = self._arias_time(cum, 0.05 * ia, g)
            t95 = self._arias_time(cum, 0.95 * ia, g)
        else:
            t5 = t95 = float("nan")
        out["t5_s"], out["t95_s"] = t5, t95
        out["d5_95_s"] = t95 - t5 if ia > 0.0 else 0.0
        t_first, t_last = self._bracket(thr)
        out["bracketed_start_s"], out["bracketed_end_s"] = t_first, t_last
        out["bracketed_s"] = t_last - t_first if np.isfinite(t_first) else 0.0
        out["threshold_m_s2"] = thr
        return out

    def _peak_v_d(self) -> tuple[float, float]:
        """Exact peaks of |v| and |d| of the piecewise polynomials over [t0, t_end]."""
        h = self._dt
        a0, a1 = self._a[:-1], self._a[1:]
        v0, d0 = self._v[:-1], self._d[:-1]
        m = (a1 - a0) / h
        # v extremum where a(s) = a0 + m s = 0 inside the interval
        with np.errstate(divide="ignore", invalid="ignore"):
            s_v = np.where((a0 * a1 < 0.0), -a0 / m, np.nan)
        v_in = v0 + s_v * (a0 + 0.5 * m * s_v)
        pgv = float(max(np.max(np.abs(self._v)), np.nanmax(np.abs(v_in), initial=0.0)))
        # d extremum where v(s) = v0 + a0 s + (m/2) s² = 0 inside the interval
        cands = []
        c2, c1, c0 = 0.5 * m, a0, v0
        with np.errstate(divide="ignore", invalid="ignore"):
            disc = c1 * c1 - 4.0 * c2 * c0
            sq = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
            q = -0.5 * (c1 + np.where(c1 >= 0.0, sq, -sq))
            quad = c2 != 0.0
            cands.append(np.where(quad, q / c2, np.where(c1 != 0.0, -c0 / c1, np.nan)))
            cands.append(np.where(quad, c0 / q, np.nan))
        pgd = float(np.max(np.abs(self._d)))
        for s in cands:
            s = np.where((s > 0.0) & (s < h), s, np.nan)
            d_in = d0 + s * (v0 + s * (0.5 * a0 + m * s / 6.0))
            pgd = max(pgd, float(np.nanmax(np.abs(d_in), initial=0.0)))
        return pgv, pgd

    def _arias_time(self, cum: np.ndarray, level: float, g: float) -> float:
        """First time [s] at which the cumulative Arias intensity reaches ``level``."""
        k = int(np.searchsorted(cum, level, side="left"))
        if k == 0:
            return float(self._t[0])
        k -= 1  # cum[k] < level <= cum[k+1]
        a0 = self._a[k]
        m = (self._a[k + 1] - a0) / self._dt
        c = np.pi / (2.0 * g)
        target = level - cum[k]
        lo, hi = 0.0, self._dt
        for _ in range(80):  # bisection on the monotone cubic ∫_0^s (a0 + m σ)² dσ
            mid = 0.5 * (lo + hi)
            val = c * mid * (a0 * a0 + mid * (a0 * m + mid * m * m / 3.0))
            if val < target:
                lo = mid
            else:
                hi = mid
            if hi - lo <= 4e-16 * max(1.0, abs(self._t[k])):
                break
        return float(self._t[k] + 0.5 * (lo + hi))

    def _bracket(self, thr: float) -> tuple[float, float]:
        """First and last time [s] at which the piecewise-linear |a| reaches ``thr``."""
        a = self._a
        over = np.flatnonzero(np.abs(a) >= thr)
        if over.size == 0:
            return float("nan"), float("nan")

        def crossing(k_in: int, k_out: int) -> float:
            # linear a from a[k_in] (|.| < thr) to a[k_out] (|.| >= thr) crosses sign(a_out)·thr
            level = np.copysign(thr, a[k_out])
            frac = (level - a[k_in]) / (a[k_out] - a[k_in])
            return float(self._t[k_in] + frac * (self._t[k_out] - self._t[k_in]))

        i, j = int(over[0]), int(over[-1])
        t_first = float(self._t[0]) if i == 0 else crossing(i - 1, i)
        t_last = float(self._t[-1]) if j == a.size - 1 else crossing(j + 1, j)
        return t_first, t_last


@functools.lru_cache(maxsize=8)
def _read_cached(path: str, mtime_ns: int, size: int, units: str) -> Accelerogram:
    """The record at ``path`` read once per version of the file (its modification time and
    size are part of the key), so that a model that checks its record in ``build`` and uses it
    in ``prepare`` parses it once. Accelerograms are immutable (scaling, shifting copy)."""
    if path.lower().endswith(".at2"):
        return Accelerogram.from_at2(path)
    return Accelerogram.from_text(path, units=units)


def read_record(path: str | Path, *, units: str = "m/s2", scale: float = 1.0,
                start: float = 0.0, model: str = "record") -> Accelerogram:
    """A model's accelerogram parameter: the PEER ``.AT2`` file (units from its header) or
    two-column text file (time [s], acceleration in ``units``) at ``path``, scaled by ``scale``
    and starting at ``start`` [s]. Errors are :class:`~mbs.base.errors.ModelError` prefixed
    with ``model`` and naming the parameter (``record``, ``record_units``) and the file."""
    if not str(path):
        raise ModelError(f"{model}: parameter record: give the accelerogram file (.AT2 or "
                         "two-column text), e.g. --set record=quake.AT2")
    file = Path(str(path))
    if not file.is_file():
        raise ModelError(f"{model}: parameter record: no such file {str(file)!r}")
    if str(units).lower() not in UNIT_FACTORS:
        raise ModelError(f"{model}: parameter record_units must be one of "
                         f"{list(UNIT_FACTORS)}, got {units!r}")
    try:
        st = file.stat()
        rec = _read_cached(str(file.resolve()), st.st_mtime_ns, st.st_size, str(units).lower())
    except (ValueError, OSError, UnicodeError) as exc:
        raise ModelError(f"{model}: parameter record: {file} does not parse as an "
                         f"accelerogram: {exc}") from None
    return rec.scaled(float(scale)).shifted(float(start))


# --------------------------------------------------------------------------------------------
# three components
# --------------------------------------------------------------------------------------------


class GroundMotion:
    """Up to three accelerograms along the world axes X, Y, Z (a missing axis stays at rest).

    ``GroundMotion(x=Accelerogram..., z=Accelerogram...)``; at least one component is needed.
    """

    AXES = ("x", "y", "z")

    def __init__(
        self,
        x: Accelerogram | None = None,
        y: Accelerogram | None = None,
        z: Accelerogram | None = None,
    ):
        comps = {"x": x, "y": y, "z": z}
        for axis, rec in comps.items():
            if rec is not None and not isinstance(rec, Accelerogram):
                raise TypeError(
                    f"GroundMotion: {axis} must be an Accelerogram or None; got "
                    f"{type(rec).__name__}"
                )
        if all(rec is None for rec in comps.values()):
            raise ValueError("GroundMotion: give at least one of x, y, z")
        self._comps = comps

    @property
    def components(self) -> dict[str, Accelerogram]:
        """The present components, keyed by axis name."""
        return {k: v for k, v in self._comps.items() if v is not None}

    def __getitem__(self, axis: str) -> Accelerogram | None:
        if axis not in self._comps:
            raise KeyError(f"GroundMotion: axis must be one of {list(self.AXES)}; got {axis!r}")
        return self._comps[axis]

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.components.items())
        return f"GroundMotion({inner})"

    @property
    def t0(self) -> float:
        """Earliest first-sample time of the components [s]."""
        return min(rec.t0 for rec in self.components.values())

    @property
    def t_end(self) -> float:
        """Latest last-sample time of the components [s]."""
        return max(rec.t_end for rec in self.components.values())

    def motion(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(d [m], v [m/s], a [m/s²])``, each of shape ``(3,) + shape(t)`` (rows X, Y, Z)."""
        t = np.asarray(t, dtype=np.float64)
        out = np.zeros((3, 3) + t.shape)
        for i, axis in enumerate(self.AXES):
            rec = self._comps[axis]
            if rec is not None:
                d, v, a = rec.motion(t)
                out[0, i], out[1, i], out[2, i] = d, v, a
        return out[0], out[1], out[2]

    def shifted(self, t_start: float) -> GroundMotion:
        """All components moved by the same time so that the earliest starts at ``t_start``."""
        delta = float(t_start) - self.t0
        return GroundMotion(
            **{k: (None if v is None else v.shifted(v.t0 + delta)) for k, v in self._comps.items()}
        )

    def tables(self) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """:meth:`Accelerogram.table` of each present component, keyed by axis."""
        return {k: v.table() for k, v in self.components.items()}

    def measures(self, threshold: float | None = None,
                 g: float = STANDARD_GRAVITY) -> dict[str, dict[str, float]]:
        """:meth:`Accelerogram.measures` of each present component, keyed by axis."""
        return {k: v.measures(threshold, g) for k, v in self.components.items()}
