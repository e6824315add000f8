"""Mode labels from energy shares: which coordinate group carries a mode, and for rotor blades
which multi-blade pattern (collective, asymmetric pitch or yaw, differential).

Energy shares. A mode shape ``x`` (complex, the rows of :attr:`Modes.shapes`) is split into
coordinate groups ``g`` (index sets ``I_g``); the share of group ``g`` is

    e_g = Re(x_gᴴ·W_gg·x_g) / Σ_h Re(x_hᴴ·W_hh·x_h),     x_g = x[I_g],  W_gg = W[I_g, I_g],

with ``W = M`` (kinetic energy, the default: the full mass block of each group, its
off-diagonal terms included) or ``W = K`` (potential energy, ``K = M·(−∂q̈/∂q)``, symmetrized),
which separates modes whose kinetic shares are ambiguous (a stiff, light group against a soft,
heavy one). The label is that of the group with the largest share.

Blades. ``blades`` lists the coordinates of each of N blades (the same DOFs in the same order,
blades numbered in the sense of rotation) and the family and order of each DOF, e.g.
``("flap", 1)``; the coordinates of DOF ``j`` of all blades form the group ``blade <family>
<order>``. Its pattern over the blades, ``x_k`` (k = 1..N at azimuths ψ_k), is expanded in
multi-blade coordinates (Bir 2008, as :func:`mbs.analysis.linearize.mbc_transform`),

    x_k = a_0 + Σ_h (a_hc·cos hψ_k + a_hs·sin hψ_k) [+ a_d·(−1)^(k−1) for even N],

and the energy of the group is divided in proportion to ``N|a_0|²`` (collective),
``(N/2)(|a_hc|² + |a_hs|²)`` (asymmetric, harmonic h) and ``N|a_d|²`` (differential): Parseval's
identity of the orthogonal patterns, exact for identical blades. An asymmetric first-harmonic
mode is called after its larger part: the cosine part (``pitch`` by default: ∝ cos ψ, the blade
that points up against the one pointing down — a nodding moment) or the sine part (``yaw``:
∝ sin ψ, the horizontal blades against each other). ψ is the azimuth from the vertical (blade
pointing up) in the sense of rotation: for a system in blade coordinates blade k sits at
``azimuth + 2π(k − 1)/N − up``; for an :class:`MBCModel` the cosine and sine coordinates
``<name>@1c``, ``<name>@1s`` refer to its own azimuth, whose zero is ``up`` away from the vertical.

Labels read ``"<ordinal> <stem>"``: the stem is the group's name for a group of ``groups``
(``"1st tower fore-aft"``), ``"blade <kind> <family>[ <direction>]"`` for a blade group
(``"2nd blade asymmetric flap pitch"``); the ordinal numbers the modes of one stem by
ascending frequency. :class:`ModeLabel` keeps the pieces and every share, so that a caller can
map them to its own names.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..base.errors import ModelError
from .linearize import LinearModel, MBCModel, Modes, _mbc_blocks, _mbc_columns

__all__ = ["BladeCoordinates", "ModeLabel", "energy_shares", "label_modes", "ordinal"]

#: The group of the coordinates that no group names.
OTHER = "other"


@dataclass(frozen=True)
class BladeCoordinates:
    """The blade coordinates of a rotor, for :func:`label_modes`.

    Attributes:
        names: ``names[k][j]``: the name of DOF ``j`` of blade ``k + 1`` (blades in the sense of
            rotation, the same DOFs in the same order on every blade). For an
            :class:`MBCModel` only blade 1's names are used: its coordinates are
            ``<blade 1 name>@<0 | 1c | 1s | … | d>``.
        families: per DOF ``j`` its family and order, e.g. ``("flap", 1)``, ``("edge", 1)``.
        azimuth: the azimuth of blade 1 at the operating point [rad] (blade coordinates only).
        up: the azimuth [rad] at which a blade points vertically up (module docstring).
        cyclic_names: the names of the cosine and sine first-harmonic patterns.
    """

    names: Sequence[Sequence[str]]
    families: Sequence[tuple[str, int]]
    azimuth: float = 0.0
    up: float = 0.0
    cyclic_names: tuple[str, str] = ("pitch", "yaw")

    def __post_init__(self) -> None:
        nb = len(self.names)
        if nb == 0:
            raise ModelError("BladeCoordinates: names lists no blade")
        per = {len(b) for b in self.names}
        if len(per) != 1 or 0 in per:
            raise ModelError("BladeCoordinates: every blade must list the same, non-zero number "
                             f"of coordinates; got {[len(b) for b in self.names]}")
        if len(self.families) != len(self.names[0]):
            raise ModelError(f"BladeCoordinates: families gives {len(self.families)} entries "
                             f"for {len(self.names[0])} coordinates per blade")
        for j, fam in enumerate(self.families):
            if len(fam) != 2 or not isinstance(fam[0], str) or int(fam[1]) < 1:
                raise ModelError(f"BladeCoordinates: families[{j}] must be (family, order ≥ 1), "
                                 f"got {fam!r}")

    @property
    def n_blades(self) -> int:
        """Number N of blades."""
        return len(self.names)

    def group(self, j: int) -> str:
        """The group name ``blade <family> <order>`` of DOF ``j``."""
        family, order = self.families[j]
        return f"blade {family} {int(order)}"


@dataclass(frozen=True)
class ModeLabel:
    """The label of one mode (:func:`label_modes`).

    Attributes:
        label: ``"<ordinal> <stem>"``, e.g. ``"1st tower fore-aft"``,
            ``"1st blade asymmetric flap yaw"``.
        stem: the label without the ordinal.
        group: the group with the largest share (``"blade flap 1"`` for a blade group).
        share: its energy share (0…1).
        shares: the share of every group (they sum to 1).
        kind: for a blade group ``"collective"``, ``"asymmetric"`` or ``"differential"``;
            ``""`` otherwise.
        direction: for an asymmetric blade mode the pattern: ``cyclic_names[0]`` or ``[1]``
            for the first harmonic, ``"cos h"`` or ``"sin h"`` for a harmonic h ≥ 2; else ``""``.
        kind_shares: for a blade group the shares of its energy in its multi-blade patterns
            (``"collective"``, ``"1c"``, ``"1s"``, …, ``"differential"``), else empty.
        order: the ordinal: the rank of the mode by frequency among the modes of its stem.
        frequency: the mode's natural frequency [Hz].
    """

    label: str
    stem: str
    group: str
    share: float
    shares: dict[str, float]
    kind: str
    direction: str
    kind_shares: dict[str, float]
    order: int
    frequency: float


def ordinal(k: int) -> str:
    """``1st``, ``2nd``, ``3rd``, ``4th``, …, ``11th``, ``12th``, ``13th``, ``21st``, …"""
    k = int(k)
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"


def _system(system: LinearModel | MBCModel) -> tuple[list[str], NDArray, NDArray, bool]:
    """Names, mass and symmetric physical stiffness ``M·(−∂q̈/∂q)`` of ``system``; and whether
    it is in multi-blade coordinates."""
    if isinstance(system, LinearModel):
        names, mass = list(system.coord_names), np.asarray(system.mass, dtype=float)
    elif isinstance(system, MBCModel):
        names, mass = list(system.names), np.asarray(system.mass, dtype=float)
    else:
        raise ModelError(f"label_modes: system must be a LinearModel or an MBCModel, got "
                         f"{type(system).__name__}")
    n = len(names)
    K = mass @ -np.asarray(system.A, dtype=float)[n:, :n]
    return names, mass, 0.5 * (K + K.T), isinstance(system, MBCModel)


def _groups(names: list[str], groups: Mapping[str, Sequence[str]],
            blades: BladeCoordinates | None, mbc: bool
            ) -> tuple[dict[str, list[int]], dict[str, tuple[int, list[list[int]]]]]:
    """Index sets of the groups, and per blade group its DOF layout: ``(N, rows)``, ``rows``
    one index list per DOF of the group — the blades' coordinates, or for an MBC system the
    coordinates ``@0, @1c, @1s, …`` in the order of ``_mbc_columns``."""
    index = {name: i for i, name in enumerate(names)}
    out: dict[str, list[int]] = {}
    layout: dict[str, tuple[int, list[list[int]]]] = {}
    taken: dict[int, str] = {}

    def claim(i: int, group: str) -> None:
        if i in taken and taken[i] != group:
            raise ModelError(f"label_modes: coordinate '{names[i]}' is in groups "
                             f"'{taken[i]}' and '{group}'; give each coordinate one group")
        taken[i] = group
        out.setdefault(group, []).append(i)

    if blades is not None:
        nb = blades.n_blades
        for j in range(len(blades.families)):
            if mbc:
                if nb < 3:
                    raise ModelError(f"label_modes: multi-blade coordinates need at least 3 "
                                     f"blades; blades lists {nb}")
                wanted = [f"{blades.names[0][j]}@{c}" for c in _mbc_columns(nb)]
            else:
                wanted = [blades.names[k][j] for k in range(nb)]
            missing = [w for w in wanted if w not in index]
            if missing:
                raise ModelError(f"label_modes: blade coordinates {missing} are not among the "
                                 f"system's coordinates {names}")
            g = blades.group(j)
            rows = [index[w] for w in wanted]
            for i in rows:
                claim(i, g)
            layout.setdefault(g, (nb, []))[1].append(rows)
    for stem, patterns in groups.items():
        if isinstance(patterns, str):
            raise ModelError(f"label_modes: groups[{stem!r}] must be a list of names or "
                             f"patterns, got the string {patterns!r}")
        matched = [i for i, name in enumerate(names) if taken.get(i) not in layout
                   if any(fnmatch.fnmatchcase(name, p) for p in patterns)]
        if not matched:
            raise ModelError(f"label_modes: groups[{stem!r}] = {list(patterns)} matches no "
                             f"coordinate of {names}")
        for i in matched:
            claim(i, stem)
    rest = [i for i in range(len(names)) if i not in taken]
    if rest:
        out[OTHER] = rest
    return out, layout


def energy_shares(shape: NDArray, weight: NDArray, groups: Mapping[str, Sequence[int]]
                  ) -> dict[str, float]:
    """The share of each group (index lists) in ``Σ_g |Re(x_gᴴ·W_gg·x_g)|`` for the shape ``x``
    (n,) and the weight ``W`` (n × n, the mass or stiffness matrix); they sum to 1 (all 0 for a
    zero shape)."""
    x = np.asarray(shape, dtype=complex)
    e = {g: abs(float(np.real(x[idx].conj() @ weight[np.ix_(idx, idx)] @ x[idx])))
         for g, idx in groups.items()}
    total = sum(e.values())
    return {g: (v / total if total > 0 else 0.0) for g, v in e.items()}


def _blade_patterns(x: NDArray, nb: int, rows: list[list[int]], blades: BladeCoordinates,
                    mbc: bool) -> dict[str, float]:
    """Shares of a blade group's energy in its multi-blade patterns (module docstring)."""
    cols = _mbc_columns(nb) if nb >= 3 else (["0", "d"] if nb == 2 else ["0"])
    weights = {"0": nb, "d": nb}
    energy = dict.fromkeys(cols, 0.0)
    for idx in rows:
        if mbc:
            z = x[idx].copy()
            up = float(blades.up)
            for h in range(1, (nb - 1) // 2 + 1):
                ic, is_ = cols.index(f"{h}c"), cols.index(f"{h}s")
                c, s = z[ic], z[is_]
                z[ic] = c * np.cos(h * up) + s * np.sin(h * up)
                z[is_] = s * np.cos(h * up) - c * np.sin(h * up)
        else:
            az = float(blades.azimuth) - float(blades.up) + 2.0 * np.pi * np.arange(nb) / nb
            if nb >= 3:
                z = np.linalg.solve(_mbc_blocks(az)[0], x[idx])
            elif nb == 2:
                z = np.array([0.5 * (x[idx[0]] + x[idx[1]]), 0.5 * (x[idx[0]] - x[idx[1]])])
            else:
                z = x[idx]
        for c, zc in zip(cols, z):
            energy[c] += weights.get(c, 0.5 * nb) * float(abs(zc)) ** 2
    total = sum(energy.values())
    names = {"0": "collective", "d": "differential"}
    return {names.get(c, c): (v / total if total > 0 else 0.0) for c, v in energy.items()}


def _blade_stem(family: str, parts: dict[str, float], blades: BladeCoordinates
                ) -> tuple[str, str, str]:
    """(stem, kind, direction) of a blade group from its pattern shares."""
    if len(parts) == 1:
        return f"blade {family}", "", ""
    asym = {c: v for c, v in parts.items() if c not in ("collective", "differential")}
    harmonics = sorted({int(c[:-1]) for c in asym})
    totals = {"collective": parts.get("collective", 0.0),
              "differential": parts.get("differential", 0.0),
              **{f"h{h}": asym[f"{h}c"] + asym[f"{h}s"] for h in harmonics}}
    best = max(totals, key=totals.get)
    if best in ("collective", "differential"):
        return f"blade {best} {family}", best, ""
    h = int(best[1:])
    cos_part = asym[f"{h}c"] >= asym[f"{h}s"]
    if h == 1:
        direction = blades.cyclic_names[0 if cos_part else 1]
    else:
        direction = f"{'cos' if cos_part else 'sin'} {h}"
    return f"blade asymmetric {family} {direction}", "asymmetric", direction


def label_modes(system: LinearModel | MBCModel, modes: Modes,
                groups: Mapping[str, Sequence[str]], *, blades: BladeCoordinates | None = None,
                energy: str = "kinetic") -> list[ModeLabel]:
    """A :class:`ModeLabel` per mode of ``modes`` (in its order), from energy shares (module
    docstring).

    Args:
        system: the :class:`LinearModel` or :class:`MBCModel` the modes are of (its mass
            matrix, state matrix and coordinate names; ``modes.names`` must be its names).
        modes: the modes (:func:`mbs.analysis.linearize.modes`).
        groups: ``{stem: [names or fnmatch patterns]}`` of the coordinates that are not blade
            coordinates, e.g. ``{"tower fore-aft": ["tower.bend_z*"], "drivetrain":
            ["drivetrain"]}``; a coordinate in no group and no blade belongs to ``"other"``.
        blades: the blade coordinates (:class:`BladeCoordinates`), or ``None``.
        energy: ``"kinetic"`` (``W = M``) or ``"potential"`` (``W = K``).

    Raises:
        ModelError: a pattern matching nothing, a coordinate in two groups, blade names not in
            the system, names of ``modes`` not those of ``system``, an unknown ``energy``.
    """
    names, mass, stiff, mbc = _system(system)
    if list(modes.names) != names:
        raise ModelError("label_modes: the modes are not of this system: their coordinates "
                         f"{list(modes.names)} differ from {names}")
    if energy not in ("kinetic", "potential"):
        raise ModelError(f"label_modes: energy must be 'kinetic' or 'potential', got {energy!r}")
    weight = mass if energy == "kinetic" else stiff
    index, layout = _groups(names, groups, blades, mbc)
    family = {blades.group(j): blades.families[j][0] for j in range(len(blades.families))} \
        if blades is not None else {}
    pieces = []
    for k in range(len(modes)):
        x = modes.shapes[:, k]
        shares = energy_shares(x, weight, index)
        group = max(shares, key=shares.get)
        if group in layout:
            nb, rows = layout[group]
            parts = _blade_patterns(x, nb, rows, blades, mbc)
            stem, kind, direction = _blade_stem(family[group], parts, blades)
        else:
            parts, stem, kind, direction = {}, group, "", ""
        pieces.append((stem, group, shares, kind, direction, parts))
    order = np.argsort(modes.frequency, kind="stable")
    counts: dict[str, int] = {}
    ranks = [0] * len(pieces)
    for k in order:
        stem = pieces[k][0]
        counts[stem] = counts.get(stem, 0) + 1
        ranks[k] = counts[stem]
    return [ModeLabel(label=f"{ordinal(ranks[k])} {stem}", stem=stem, group=group,
                      share=shares[group], shares=shares, kind=kind, direction=direction,
                      kind_shares=parts, order=ranks[k], frequency=float(modes.frequency[k]))
            for k, (stem, group, shares, kind, direction, parts) in enumerate(pieces)]
