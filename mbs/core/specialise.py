"""Model-specialised right-hand sides: the state derivative of one model's *structure* as
generated straight-line numba code, its numbers read from a flat array.

:func:`generate` writes, from a :class:`~mbs.core.compiled.CompiledModel`, the Python source of
``rhs(t, y, dy, p) -> int64`` (the status codes of :mod:`mbs.base.codes`; numba signature
:data:`~mbs.base.signatures.SPECIALISED_RHS_SIGNATURE`) that computes what
:func:`mbs.core.kernels.state_derivative` computes — the recursive kinematics (Featherstone
(2008) §4: ρ = u + A_pm·d, A_b = A_p·A_pm·R, J_b = X_bp·J_p + joint columns, γ_b), the body
equations M_b·ẇ_b + h_b = f_b and their virtual-work assembly M = Σ J_bᵀ M_b J_b,
B = Σ J_bᵀ (M_b γ_b + h_b), S = Σ J_bᵀ f_b (Eq. 10), the partitioned solve
M_FF·q̈_F = S_F − B_F − M_FP·q̈_P (Eq. 13) — with the tree unrolled, the joint types known, and
every entry that is structurally zero (a zero mass-centre offset or marker offset, an identity
marker orientation, an axis along a coordinate axis, zero off-diagonal inertia, a massless
frame) left out of the code by :mod:`mbs.core.straight_line`. M_FF is factorised unrolled as
L·D·Lᵀ (Golub & Van Loan (2013) §4.1.2: no square roots; a pivot that is not > 0 is
``SINGULAR_MASS``, as the generic Cholesky's). The prescribed coordinates' laws with closed
forms (:mod:`mbs.core.motion`: constant, polynomial, harmonic pulse, spin-up) are evaluated in
the code. The reactions S_P are not formed: the samples' accelerations and reactions come from
the generic ``SAMPLES`` kernel.

The numbers — masses, inertias, offsets, marker rotations, general axes, gravity, stiffnesses,
dampings, rest lengths, drive coefficients, armatures, law parameters — are the array ``p``
(:attr:`SpecialisedRHS.params`), so that the source depends on the structure alone: its hash is
the cache key (:func:`structure_key`), two models of equal structure share the file, and a
sweep over numbers that keeps the zero pattern reuses the compiled kernel. Within a process a
model of a :func:`structure_fingerprint` generated before is not generated again:
:func:`reuse` gathers its p from its arrays where the first model's numbers came from.

Out of scope (``None`` with the reason, :func:`scope_reason`): flexible bodies, user forces,
user or sampled prescribed motions, and more than :data:`MAX_COORDINATES` coordinates.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..base.codes import (
    FREE,
    LAW_CONSTANT,
    LAW_HARMONIC_PULSE,
    LAW_POLYNOMIAL,
    LAW_SPINUP,
    LAW_TABLE,
    LAW_USER,
    NON_FINITE,
    OK,
    PRISMATIC,
    REVOLUTE,
    SINGULAR_MASS,
)
from ..base.files import write_atomic
from ..base.signatures import SPECIALISED_RHS_SIGNATURE, FunctionPointer
from .straight_line import (
    IDENTITY,
    ONE,
    ZERO,
    ZERO3,
    Expr,
    Program,
    add,
    const,
    cross,
    div,
    dot,
    is_zero,
    matmul,
    matTvec,
    matvec,
    mul,
    neg,
    transpose,
    vadd,
    vneg,
)

#: The most velocity coordinates a model may have for a specialised right-hand side. The
#: unrolled code grows as the cube of the coordinates of a chain (the Jacobian columns of every
#: body, Σ J_bᵀ M_b J_b, the factorisation), and numba's cold compile of it at ~6–9 ms a line
#: (2 cores, NUMBA_OPT 1) with it: 80 lines for rotor_column (0.6 s), ~1000–1850 lines for the
#: random trees of 9–12 coordinates of ``tests/test_specialise.py`` (8–11 s), 2900 lines for a
#: 12-link chain, 7300 for 20 links, 15 300 for 30 — a minute or more, more than a run saves.
MAX_COORDINATES = 12

#: Changes with every change of the generated code's meaning (part of the cache key).
GENERATOR_VERSION = "1"


class SpecialisedRHS(NamedTuple):
    """A loaded specialised right-hand side: the compiled ``function``, its ``pointer`` for
    the integrators' chunks, its numbers ``params`` (p), the structure ``key`` and the
    ``path`` of its source; ``seconds`` the wall time its import took (a compile when numba's
    cache did not hold it)."""

    function: object
    pointer: FunctionPointer
    params: np.ndarray
    key: str
    path: Path
    seconds: float


def scope_reason(cm) -> str | None:
    """Why ``cm`` has no specialised right-hand side, or None when it can have one."""
    a = cm.arrays
    if a.flexible is not None:
        return "the model has flexible bodies"
    if a.n_user_force:
        return "the model has a user generalized force"
    for i, kind in enumerate(a.presc_kind):
        if kind == LAW_TABLE:
            return f"prescribed coordinate '{cm.prescribed_names[i]}' follows a sampled law"
        if kind == LAW_USER:
            return f"prescribed coordinate '{cm.prescribed_names[i]}' follows a user law"
        if kind not in (LAW_CONSTANT, LAW_POLYNOMIAL, LAW_HARMONIC_PULSE, LAW_SPINUP):
            return f"prescribed coordinate '{cm.prescribed_names[i]}' has law kind {kind}"
    if a.nv > MAX_COORDINATES:
        return (f"the model has {a.nv} velocity coordinates, more than the "
                f"{MAX_COORDINATES} of unrolled code (MAX_COORDINATES)")
    return None


class _Body(NamedTuple):
    r: list
    A: list
    wl: list  # ṙ (world)
    wa: list  # ω (body axes)
    gl: list  # γ, linear part
    ga: list  # γ, angular part
    J: dict  # velocity index → (linear column, angular column)


_WORLD = _Body(ZERO3, IDENTITY, ZERO3, ZERO3, ZERO3, ZERO3, {})


class _Generator:
    """One pass over the compiled arrays, emitting into a :class:`Program` and numbering the
    model's nonzero numbers into ``params``, with where each came from in ``sources``.

    Every decision of the emitted code on a number of the model must be one that
    :func:`structure_fingerprint` holds: whether it is exactly zero (:meth:`number`), whether
    a marker rotation is the identity (:meth:`rotation`), the sign of an axis along a
    coordinate axis (:meth:`axis`), whether a mass is positive; the integer arrays, shapes and
    scalars are held whole."""

    def __init__(self, cm):
        self.cm = cm
        self.a = cm.arrays
        self.prog = Program()
        self.params: list[float] = []
        self.sources: list[tuple[str, int]] = []  # (ModelArrays field, flat index) of a slot

    # -- numbers ----------------------------------------------------------------------------
    def number(self, field: str, *index: int) -> Expr:
        """The number ``getattr(arrays, field)[index]``: structurally zero, or the next slot
        of p."""
        if float(getattr(self.a, field)[index]) == 0.0:
            return ZERO
        return self.slot(field, *index)

    def slot(self, field: str, *index: int) -> Expr:
        """The next slot of p, whatever the number's value (law parameters)."""
        array = getattr(self.a, field)
        k = len(self.params)
        self.params.append(float(array[index]))
        self.sources.append((field, int(np.ravel_multi_index(index, array.shape))))
        return self.prog.assign(f"p{k}", f"p[{k}]")

    def vector(self, field: str, *index: int) -> list[Expr]:
        """The numbers of the row ``getattr(arrays, field)[index]``."""
        row = getattr(self.a, field)[index]
        return [self.number(field, *index, j) for j in range(row.shape[0])]

    def rotation(self, b: int) -> list[list[Expr]]:
        """Body b's marker rotation A_pm: the identity (structure) or nine numbers."""
        if np.array_equal(self.a.mrot[b], np.eye(3)):
            return IDENTITY
        return [[self.number("mrot", b, i, j) for j in range(3)] for i in range(3)]

    def axis(self, b: int) -> tuple[list[Expr], int]:
        """The joint axis: ±1 on one coordinate axis (structure, returned as its index) or
        three numbers (index −1)."""
        ax = self.a.axis[b]
        nonzero = np.flatnonzero(ax)
        if nonzero.size == 1:
            k = int(nonzero[0])
            return [const(np.sign(ax[k])) if i == k else ZERO for i in range(3)], k
        return self.vector("axis", b), -1

    # -- the program ------------------------------------------------------------------------
    def run(self) -> list[str]:
        """The lines of the function body: the state read, the laws, the kinematics, the
        forces, the assembly, the solve (Eq. 13) and dy written, dead code dropped."""
        a, prog = self.a, self.prog
        nq, nv = a.nq, a.nv
        q = [prog.assign(f"q{i}", f"y[{i}]") for i in range(nq)]
        v = [prog.assign(f"v{i}", f"y[{nq + i}]") for i in range(nv)]
        # NON_FINITE for a non-finite state, as the generic kernel (0·y is NaN for inf/NaN)
        prog.effect([f"if not np.isfinite({' + '.join(f'0.0 * {x.code}' for x in q + v)}):",
                     f"    return {NON_FINITE}"])
        qdd_p = self.prescribed(q, v)
        bodies = self.kinematics(q, v)
        wrench = self.forces(bodies)
        free = [int(i) for i in a.free_v]
        presc = [int(i) for i in a.presc_v]
        is_free = np.zeros(nv, dtype=bool)
        is_free[free] = True
        m_terms: dict = {}
        rhs_terms: dict = {i: [] for i in free}
        self.body_terms(bodies, wrench, is_free, m_terms, rhs_terms)
        self.coordinate_forces(q, v, is_free, rhs_terms)
        for i in free:  # rotor inertias on the joints' coordinates (armature)
            m_terms.setdefault((i, i), []).append(self.number("armature", i))
        for k, j in enumerate(presc):  # rhs_F = S_F − B_F − M_FP·q̈_P   (Eq. 13)
            for i in free:
                mij = add(prog, *m_terms.get((i, j), []))
                rhs_terms[i].append(neg(mul(mij, qdd_p[k])))
        mff = [[add(prog, *m_terms.get((min(i, j), max(i, j)), [])) for j in free]
               for i in free]
        x = self.solve(mff, [add(prog, *rhs_terms[i]) for i in free])
        qdd = [ZERO] * nv
        for k, i in enumerate(free):
            qdd[i] = x[k]
        for k, i in enumerate(presc):
            qdd[i] = qdd_p[k]
        self.write_derivative(q, v, qdd)
        finite = " + ".join(f"0.0 * {e.code}" for e in x if e.const is None) or "0.0"
        prog.effect([f"if not np.isfinite({finite}):", f"    return {NON_FINITE}",
                     f"return {OK}"])
        return prog.lines()

    def prescribed(self, q: list, v: list) -> list[Expr]:
        """The laws' q, q̇ (into ``q``, ``v``) and q̈ (returned) of the prescribed coordinates
        (:func:`mbs.core.motion.prescribed_motion`, the same arithmetic)."""
        a, prog = self.a, self.prog
        out = []
        for i in range(a.presc_v.size):
            kind = a.presc_kind[i]
            par = a.presc_par[i]
            names = (f"law_q{i}", f"law_v{i}", f"law_a{i}")
            if kind == LAW_CONSTANT:
                qi, vi, ai = self.number("presc_par", i, 0), ZERO, ZERO
            elif kind == LAW_POLYNOMIAL:
                c = self.vector("presc_par", i)
                T = Expr("t")
                qi, vi, ai = ZERO, ZERO, ZERO
                for k in range(par.size - 1, -1, -1):
                    qi = add(prog, mul(qi, T), c[k])
                for k in range(par.size - 1, 0, -1):
                    vi = add(prog, mul(vi, T), mul(const(k), c[k]))
                for k in range(par.size - 1, 1, -1):
                    ai = add(prog, mul(ai, T), mul(const(k * (k - 1)), c[k]))
            elif kind == LAW_HARMONIC_PULSE:
                amp, om, t0, dur, ph = (self.slot("presc_par", i, j).code for j in range(5))
                te, vel, pos = f"law_te{i}", f"law_vel{i}", f"law_pos{i}"
                lq, lv, la = names
                prog.block([
                    f"if t < {t0}:",
                    f"    {lq} = 0.0", f"    {lv} = 0.0", f"    {la} = 0.0",
                    "else:",
                    f"    {te} = min(t - {t0}, {dur})",
                    f"    {vel} = {amp} / {om} * (np.sin({om} * {te} + {ph}) - np.sin({ph}))",
                    f"    {pos} = ({amp} / {om}**2 * (np.cos({ph}) - np.cos({om} * {te} + {ph}))"
                    f" - {amp} / {om} * np.sin({ph}) * {te})",
                    f"    if t - {t0} <= {dur}:",
                    f"        {lq} = {pos}", f"        {lv} = {vel}",
                    f"        {la} = {amp} * np.cos({om} * {te} + {ph})",
                    "    else:",
                    f"        {lq} = {pos} + {vel} * (t - {t0} - {dur})",
                    f"        {lv} = {vel}", f"        {la} = 0.0"], names)
                qi, vi, ai = Expr(lq), Expr(lv), Expr(la)
            else:  # LAW_SPINUP
                w, T = (self.slot("presc_par", i, j).code for j in range(2))
                c = f"law_c{i}"
                lq, lv, la = names
                prog.block([
                    "if t <= 0.0:",
                    f"    {lq} = 0.0", f"    {lv} = 0.0", f"    {la} = 0.0",
                    f"elif t <= {T}:",
                    f"    {c} = 2.0 * np.pi / {T}",
                    f"    {lq} = {w} / {T} * (0.5 * t * t + (np.cos({c} * t) - 1.0) / {c}**2)",
                    f"    {lv} = {w} / {T} * (t - np.sin({c} * t) / {c})",
                    f"    {la} = {w} / {T} * (1.0 - np.cos({c} * t))",
                    "else:",
                    f"    {lq} = {w} / {T} * (0.5 * {T} * {T}) + {w} * (t - {T})",
                    f"    {lv} = {w}", f"    {la} = 0.0"], names)
                qi, vi, ai = Expr(lq), Expr(lv), Expr(la)
            q[a.presc_q[i]] = qi
            v[a.presc_v[i]] = vi
            out.append(ai)
        return out

    def joint(self, b: int, q: list, v: list):
        """(R, d, ḋ, ω_rel, joint columns) of body b's joint: the rotation, the translation
        and its rate (marker axes), the relative angular velocity (child axes) and the
        Jacobian columns it adds, by velocity index (the linear one of a prismatic or free
        joint still to be turned by A_p·A_pm: given in marker axes)."""
        a, prog = self.a, self.prog
        jt = a.jtype[b]
        qa, va = a.qadr[b], a.vadr[b]
        R, d, dd, wrel, cols = IDENTITY, ZERO3, ZERO3, ZERO3, {}
        if jt == REVOLUTE:
            ax, k = self.axis(b)
            c = prog.call("np.cos", q[qa])
            s = prog.call("np.sin", q[qa])
            t = add(prog, ONE, neg(c))
            x, y, z = ax
            # Rodrigues: R = c·I + s·ã + (1 − c)·a·aᵀ
            R = [[add(prog, c, mul(x, mul(x, t))), add(prog, mul(x, mul(y, t)), neg(mul(z, s))),
                  add(prog, mul(x, mul(z, t)), mul(y, s))],
                 [add(prog, mul(y, mul(x, t)), mul(z, s)), add(prog, c, mul(y, mul(y, t))),
                  add(prog, mul(y, mul(z, t)), neg(mul(x, s)))],
                 [add(prog, mul(z, mul(x, t)), neg(mul(y, s))),
                  add(prog, mul(z, mul(y, t)), mul(x, s)), add(prog, c, mul(z, mul(z, t)))]]
            if k >= 0:  # about a coordinate axis: that axis is fixed
                R[k][k] = ONE
            wrel = [mul(e, v[va]) for e in ax]
            cols[va] = ("angular", ax)
        elif jt == PRISMATIC:
            ax, _ = self.axis(b)
            d = [mul(e, q[qa]) for e in ax]
            dd = [mul(e, v[va]) for e in ax]
            cols[va] = ("linear", ax)
        elif jt == FREE:
            w, x, y, z = q[qa + 3:qa + 7]
            n = prog.call("np.sqrt", add(prog, mul(w, w), mul(x, x), mul(y, y), mul(z, z)))
            w, x, y, z = (prog.local(div(e, n)) for e in (w, x, y, z))
            two = const(2.0)

            def sym(u, s, ww, r):
                return prog.local(mul(two, add(prog, mul(u, s), mul(ww, r))))

            R = [[add(prog, ONE, neg(mul(two, add(prog, mul(y, y), mul(z, z))))),
                  sym(x, y, neg(w), z), sym(x, z, w, y)],
                 [sym(x, y, w, z), add(prog, ONE, neg(mul(two, add(prog, mul(x, x), mul(z, z))))),
                  sym(y, z, neg(w), x)],
                 [sym(x, z, neg(w), y), sym(y, z, w, x),
                  add(prog, ONE, neg(mul(two, add(prog, mul(x, x), mul(y, y)))))]]
            d = q[qa:qa + 3]
            dd = v[va:va + 3]
            wrel = v[va + 3:va + 6]
            for k in range(3):
                e = [ONE if i == k else ZERO for i in range(3)]
                cols[va + k] = ("linear", e)
                cols[va + 3 + k] = ("angular", e)
        return R, d, dd, wrel, cols

    def kinematics(self, q: list, v: list) -> list[_Body]:
        """Poses, Jacobians, velocities and velocity products of every body, root to leaves
        (:func:`mbs.core.kernels_kinematics.kinematics`, the same recursion)."""
        a, prog = self.a, self.prog
        out: list[_Body] = []
        for b in range(a.nb):
            par = out[a.parent[b]] if a.parent[b] >= 0 else _WORLD
            R, d, dd, wrel, cols = self.joint(b, q, v)
            u = self.vector("offset", b)
            Apm = self.rotation(b)
            rho = vadd(prog, u, matvec(prog, Apm, d))  # ρ = u + A_pm·d
            P = matmul(prog, par.A, Apm)  # A_p·A_pm
            A = matmul(prog, P, R)
            C = transpose(matmul(prog, Apm, R))  # C = (A_pm·R)ᵀ
            r = vadd(prog, par.r, matvec(prog, par.A, rho))
            # X = A_p·ρ̃: ṙ_b = ṙ_p − X·ω_p + …
            X = [[add(prog, mul(par.A[i][1], rho[2]), neg(mul(par.A[i][2], rho[1]))),
                  add(prog, mul(par.A[i][2], rho[0]), neg(mul(par.A[i][0], rho[2]))),
                  add(prog, mul(par.A[i][0], rho[1]), neg(mul(par.A[i][1], rho[0])))]
                 for i in range(3)]
            J = {}
            for k, (jl, ja) in par.J.items():
                J[k] = (vadd(prog, jl, vneg(matvec(prog, X, ja))), matvec(prog, C, ja))
            for k, (kind, e) in cols.items():
                J[k] = ((matvec(prog, P, e), ZERO3) if kind == "linear" else (ZERO3, e))
            wp = par.wa
            w_x_rho = cross(prog, wp, rho)
            rho_rate = matvec(prog, Apm, dd)  # A_pm·ḋ
            wl = vadd(prog, par.wl, matvec(prog, par.A, vadd(prog, w_x_rho, rho_rate)))
            w_marker = matvec(prog, C, wp)  # ω_p in child axes
            wa = vadd(prog, w_marker, wrel)
            # γ_lin = γ_p,lin − X·γ_p,ang + A_p·(ω_p×(ω_p×ρ) + 2·ω_p×(A_pm·ḋ))
            t2 = cross(prog, wp, rho_rate)
            t = vadd(prog, cross(prog, wp, w_x_rho), [mul(const(2.0), e) for e in t2])
            gl = vadd(prog, par.gl, vneg(matvec(prog, X, par.ga)), matvec(prog, par.A, t))
            # γ_ang = C·γ_p,ang + (C·ω_p) × ω_rel
            ga = vadd(prog, matvec(prog, C, par.ga), cross(prog, w_marker, wrel))
            out.append(_Body(r, A, wl, wa, gl, ga, J))
        return out

    def forces(self, bodies: list[_Body]) -> dict:
        """Body wrenches [F (world); T (body axes)] as lists of terms, by body: gravity and the
        spring–dampers (:func:`mbs.core.kernels_forces.applied_forces`)."""
        a, prog = self.a, self.prog
        wrench: dict = {}

        def state(bd: int) -> _Body:
            return bodies[bd] if bd >= 0 else _WORLD

        def add_point_force(bd: int, u, F):
            if bd < 0:
                return  # the world
            lin, ang = wrench.setdefault(bd, ([[], [], []], [[], [], []]))
            fl = matTvec(prog, bodies[bd].A, F)
            for i in range(3):
                lin[i].append(F[i])
            for i, e in enumerate(cross(prog, u, fl)):
                ang[i].append(e)

        g = self.vector("gravity")
        if any(not is_zero(e) for e in g):
            for b in range(a.nb):
                if a.mass[b] > 0.0:
                    mb = self.number("mass", b)
                    add_point_force(b, self.vector("com", b),
                                    [prog.local(mul(mb, e)) for e in g])
        for e in range(a.sd_a.size):
            ia, ib = a.sd_a[e], a.sd_b[e]
            ua, ub = self.vector("pt_pos", ia), self.vector("pt_pos", ib)
            ends = []
            for pt, u in ((ia, ua), (ib, ub)):
                s = state(a.pt_body[pt])
                x_r = vadd(prog, s.r, matvec(prog, s.A, u))
                x_v = vadd(prog, s.wl, matvec(prog, s.A, cross(prog, s.wa, u)))
                ends.append((x_r, x_v))
            ba, bb = a.pt_body[ia], a.pt_body[ib]
            fa = ba if a.sd_frame[e] == 1 else -1  # the element's axes: world or a's body
            sa = state(fa)
            dx = vadd(prog, ends[1][0], vneg(ends[0][0]))
            dv = vadd(prog, ends[1][1], vneg(ends[0][1]))
            delta = matTvec(prog, sa.A, dx)
            # co-rotational rate: Δ̇ − ω_a × Δ
            rate = vadd(prog, matTvec(prog, sa.A, dv), vneg(cross(prog, sa.wa, delta)))
            k, dmp, rest = (self.vector("sd_k", e), self.vector("sd_d", e),
                            self.vector("sd_rest", e))
            lf = [add(prog, mul(k[i], add(prog, delta[i], neg(rest[i]))), mul(dmp[i], rate[i]))
                  for i in range(3)]
            F = matvec(prog, sa.A, lf)
            add_point_force(ba, ua, F)
            add_point_force(bb, ub, vneg(F))
            if fa >= 0:  # reaction torque Δ × f on the frame body
                _, ang = wrench.setdefault(fa, ([[], [], []], [[], [], []]))
                for i, x in enumerate(cross(prog, delta, lf)):
                    ang[i].append(x)
        return wrench

    def body_terms(self, bodies, wrench, is_free, m_terms, rhs_terms) -> None:
        """M += J_bᵀ·M_b·J_b over the free rows (and the free–prescribed block),
        rhs_F −= J_bᵀ·(M_b·γ_b + h_b − f_b) (Eq. 10) for every body with mass or a load, with
        M_b = [[m·I, −m·A·c̃], [m·c̃·Aᵀ, J_O]], h_b = [m·A·(ω×(ω×c)), ω×(J_O·ω)]."""
        a, prog = self.a, self.prog
        for b, body in enumerate(bodies):
            massive = a.mass[b] > 0.0 or np.any(a.inertia_o[b] != 0.0)
            if not massive and b not in wrench:
                continue
            if wrench.get(b):
                lin, ang = wrench[b]
                f = ([add(prog, *t) for t in lin], [add(prog, *t) for t in ang])
            else:
                f = (ZERO3, ZERO3)
            A = body.A
            if massive:
                m = self.number("mass", b)
                c = self.vector("com", b)
                JO = [[None] * 3 for _ in range(3)]
                for i in range(3):
                    for j in range(i, 3):
                        JO[i][j] = JO[j][i] = self.number("inertia_o", b, i, j)

                def inertia(lin, angular, m=m, c=c, JO=JO, A=A):
                    """M_b·[lin; angular]."""
                    fl = [mul(m, e) for e in vadd(prog, lin, vneg(matvec(
                        prog, A, cross(prog, c, angular))))]
                    fa = vadd(prog, [mul(m, e) for e in cross(prog, c, matTvec(prog, A, lin))],
                              matvec(prog, JO, angular))
                    return fl, fa

                F = {k: inertia(jl, ja) for k, (jl, ja) in body.J.items()}
                for i, (il, ia) in body.J.items():
                    if not is_free[i]:
                        continue
                    for k, (fl, fa) in F.items():
                        if is_free[k] and k < i:
                            continue
                        key = (i, k)
                        m_terms.setdefault(key, []).extend(
                            mul(x, y) for x, y in zip(il + ia, fl + fa, strict=True))
                w = body.wa
                gl, ga = inertia(body.gl, body.ga)
                mc = [mul(m, e) for e in matvec(prog, A, cross(prog, w, cross(prog, w, c)))]
                g = (vadd(prog, gl, mc, vneg(f[0])),
                     vadd(prog, ga, cross(prog, w, matvec(prog, JO, w)), vneg(f[1])))
            else:
                g = (vneg(f[0]), vneg(f[1]))
            for i, (il, ia) in body.J.items():
                if is_free[i]:
                    rhs_terms[i].append(neg(dot(prog, il + ia, g[0] + g[1])))

    def coordinate_forces(self, q, v, is_free, rhs_terms) -> None:
        """Coordinate spring–dampers −k·(q − q_rest) − d·q̇ and force laws Σ c_k·q̇^k."""
        a, prog = self.a, self.prog
        for e in range(a.cs_q.size):
            i = a.cs_v[e]
            if not is_free[i]:
                continue
            k, d, rest = (self.number("cs_k", e), self.number("cs_d", e),
                          self.number("cs_rest", e))
            rhs_terms[i].append(neg(add(prog, mul(k, add(prog, q[a.cs_q[e]], neg(rest))),
                                        mul(d, v[i]))))
        for e in range(a.cf_v.size):
            i = a.cf_v[e]
            if not is_free[i]:
                continue
            acc = ZERO
            for j in range(a.cf_coeff.shape[1] - 1, -1, -1):  # Horner from the highest power
                acc = add(prog, mul(acc, v[i]), self.number("cf_coeff", e, j))
            rhs_terms[i].append(acc)

    def solve(self, M: list, rhs: list) -> list[Expr]:
        """x of M·x = rhs by L·D·Lᵀ, unrolled; a pivot that is not > 0 returns
        ``SINGULAR_MASS``."""
        prog = self.prog
        n = len(rhs)
        L = [[ZERO] * n for _ in range(n)]
        D = [ZERO] * n
        inv = [ZERO] * n
        for j in range(n):
            D[j] = add(prog, M[j][j], *(neg(mul(mul(L[j][k], L[j][k]), D[k]))
                                        for k in range(j)))
            prog.effect([f"if not {D[j].code} > 0.0:", f"    return {SINGULAR_MASS}"])
            inv[j] = prog.local(div(ONE, D[j]))
            for i in range(j + 1, n):
                s = add(prog, M[i][j], *(neg(mul(mul(L[i][k], L[j][k]), D[k]))
                                         for k in range(j)))
                L[i][j] = prog.local(mul(s, inv[j]))
        z = [ZERO] * n
        for i in range(n):
            z[i] = add(prog, rhs[i], *(neg(mul(L[i][k], z[k])) for k in range(i)))
        x = [ZERO] * n
        for i in range(n - 1, -1, -1):
            x[i] = add(prog, mul(z[i], inv[i]), *(neg(mul(L[k][i], x[k]))
                                                  for k in range(i + 1, n)))
        return x

    def write_derivative(self, q, v, qdd) -> None:
        """dy = (q̇, q̈): q̇ = v, quaternions q̇ = ½ q ⊗ (0, ω)."""
        a, prog = self.a, self.prog
        lines = []
        for sq, sv in zip(a.scal_q, a.scal_v, strict=True):
            lines.append(f"dy[{sq}] = {v[sv].code}")
        half = const(0.5)
        for qa, va in zip(a.quat_q, a.quat_v, strict=True):
            for k in range(3):
                lines.append(f"dy[{qa + k}] = {v[va + k].code}")
            w, x, y, z = q[qa + 3:qa + 7]
            ox, oy, oz = v[va + 3:va + 6]
            for k, terms in enumerate((
                    (neg(mul(x, ox)), neg(mul(y, oy)), neg(mul(z, oz))),
                    (mul(w, ox), mul(y, oz), neg(mul(z, oy))),
                    (mul(w, oy), mul(z, ox), neg(mul(x, oz))),
                    (mul(w, oz), mul(x, oy), neg(mul(y, ox))))):
                lines.append(f"dy[{qa + 3 + k}] = {mul(half, add(prog, *terms)).code}")
        for i in range(a.nv):
            lines.append(f"dy[{a.nq + i}] = {qdd[i].code}")
        prog.effect(lines)


_HEADER = '''"""Model-specialised right-hand side (mbs.core.specialise), structure {key}."""

import numpy as np
from numba import njit, types

SIGNATURE = types.int64(types.float64, types.float64[::1], types.float64[::1],
                        types.float64[::1])


@njit(SIGNATURE, cache=True, _nrt=False, error_model="numpy")
def rhs(t, y, dy, p):
'''


class Generated(NamedTuple):
    """A generated right-hand side: its module ``source``, the numbers ``params`` (p) it reads
    and the structure ``key``."""

    source: str
    params: np.ndarray
    key: str


class _Recipe(NamedTuple):
    """How to gather p for any model of one fingerprint (:func:`structure_fingerprint`): the
    ``source`` and ``key`` generated for the first, ``size`` slots, and per ModelArrays field
    the slots (``positions``) that its flat entries ``indices`` fill."""

    source: str
    key: str
    size: int
    gather: tuple  # ((field, positions, indices), …)

    def params(self, arrays) -> np.ndarray:
        p = np.zeros(max(self.size, 1))  # one slot at least (see generate)
        for field, positions, indices in self.gather:
            p[positions] = np.take(getattr(arrays, field), indices)
        return p


def _recipe(source: str, key: str, sources: list[tuple[str, int]]) -> _Recipe:
    fields: dict[str, tuple[list, list]] = {}
    for k, (field, index) in enumerate(sources):
        positions, indices = fields.setdefault(field, ([], []))
        positions.append(k)
        indices.append(index)
    return _Recipe(source, key, len(sources), tuple(
        (field, np.array(positions, dtype=np.int64), np.array(indices, dtype=np.int64))
        for field, (positions, indices) in fields.items()))


#: The recipes of the structures generated in this process, by fingerprint.
_RECIPES: dict[tuple, _Recipe] = {}


def structure_fingerprint(arrays) -> tuple:
    """Everything of ``arrays`` (:class:`~mbs.core.compiled.ModelArrays`) that the generated
    source depends on, and nothing of the numbers that p carries: the scalars, dtypes and
    shapes, the integer arrays whole, which numbers are exactly zero, which marker rotations
    are the identity, the signs of the axes along a coordinate axis and which masses are
    positive (the decisions of ``_Generator`` on values), as a hashable tuple. Equal
    fingerprints give equal sources; a fingerprint may be finer than the source (two
    fingerprints, one key)."""
    layout, data = [], []
    for x in arrays:
        if isinstance(x, np.ndarray):
            layout += (x.dtype.char, x.shape)  # the layout makes the joined bytes unambiguous
            data.append((x == 0.0).tobytes() if x.dtype.kind == "f" else x.tobytes())
        else:
            layout.append(x)
    ax = arrays.axis
    on_axis = (ax != 0.0).sum(axis=1) == 1  # its length follows from axis's zero pattern
    data.append(np.sign(ax[on_axis]).tobytes())  # ±1 along a coordinate axis
    data.append(np.all(arrays.mrot == np.eye(3), axis=(1, 2)).tobytes())
    data.append((arrays.mass > 0.0).tobytes())
    return GENERATOR_VERSION, tuple(layout), b"".join(data)


def generate(cm) -> Generated:
    """The source of ``cm``'s specialised right-hand side and its numbers p, generated (and
    recorded for :func:`reuse`). Raises ValueError when the model is out of scope
    (:func:`scope_reason`)."""
    reason = scope_reason(cm)
    if reason is not None:
        raise ValueError(f"model '{cm.name}' has no specialised right-hand side: {reason}")
    gen = _Generator(cm)
    body = "".join(f"    {line}\n" for line in gen.run())
    key = structure_key(body)
    source = _HEADER.format(key=key) + body
    _RECIPES[structure_fingerprint(cm.arrays)] = _recipe(source, key, gen.sources)
    # p is never empty (a numba array argument of size 0 is fine, but one slot keeps the
    # layout the same for every model)
    return Generated(source, np.array(gen.params or [0.0]), key)


def reuse(cm) -> Generated | None:
    """What :func:`generate` gives for ``cm``, without generating: the source and key of a
    model of equal :func:`structure_fingerprint` generated in this process, and ``cm``'s own
    numbers gathered from its arrays where that model's came from (a sweep's cases: about a
    tenth of a millisecond against milliseconds). None when no such model was generated (or
    ``cm`` is out of scope)."""
    if scope_reason(cm) is not None:
        return None
    recipe = _RECIPES.get(structure_fingerprint(cm.arrays))
    if recipe is None:
        return None
    return Generated(recipe.source, recipe.params(cm.arrays), recipe.key)


def structure_key(body: str) -> str:
    """The cache key of a generated function body: it holds the structure and nothing of the
    numbers (those are p), so its hash is the structure's."""
    digest = hashlib.sha256(f"{GENERATOR_VERSION}\n{body}".encode())
    return digest.hexdigest()[:20]


def specialised_folder() -> Path:
    """``specialised/`` in numba's cache directory of this version of the kernels
    (:mod:`mbs._kernel_cache`)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        from numba.core.config import CACHE_DIR

        base = CACHE_DIR or os.path.join(os.path.expanduser("~"), ".cache", "mbs", "numba")
    return Path(base) / "specialised"


_LOADED: dict = {}


def load(source: str, key: str) -> tuple[object, Path, float]:
    """Write ``source`` (atomically, only when the file differs, so that numba's cache of it
    stays valid) into :func:`specialised_folder` and import its ``rhs``, compiled by numba or
    loaded from numba's cache; once per process and structure. Returns (function, path, key,
    seconds the import took)."""
    if key in _LOADED:
        return _LOADED[key]
    path = specialised_folder() / f"rhs_{key}.py"
    data = source.encode()
    if not path.exists() or path.read_bytes() != data:
        write_atomic(path, lambda f: f.write(data))
    name = f"mbs_specialised_{key}"
    start = time.perf_counter()
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _LOADED[key] = (module.rhs, path, time.perf_counter() - start)
    return _LOADED[key]


def specialise(cm) -> tuple[SpecialisedRHS | None, str]:
    """``cm``'s specialised right-hand side, generated, written and compiled (or loaded from
    the caches) once per model and process; ``(None, reason)`` for a model out of scope,
    ``(rhs, "")`` otherwise."""
    reason = scope_reason(cm)
    if reason is not None:
        return None, reason
    if cm._specialised is None:
        generated = reuse(cm)
        if generated is None:
            generated = generate(cm)
        function, path, seconds = load(generated.source, generated.key)
        cm._specialised = SpecialisedRHS(function, FunctionPointer(
            function, SPECIALISED_RHS_SIGNATURE), generated.params, generated.key, path,
            seconds)
    return cm._specialised, ""


__all__ = ["GENERATOR_VERSION", "MAX_COORDINATES", "Generated", "SpecialisedRHS", "generate",
           "load", "reuse", "scope_reason", "specialise", "specialised_folder",
           "structure_fingerprint", "structure_key"]
