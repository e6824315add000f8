"""Linear analysis of the turbine: labelled standstill modes, component finite-element
frequencies, the Campbell diagram in multi-blade coordinates, frequency responses from ground
acceleration, and the text of ``mbs analytic wind_turbine``."""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from mbs.analysis.linearize import (
    frequency_response,
    linearize,
    mbc_average,
    mbc_transform,
    modes,
    track_modes,
)
from mbs.flex.fem import beam_fe, beam_modes, modal_reduction, tube_section
from mbs.models import rotor_column as rc

from .assembly import compiled
from .components import rotor_properties
from .parameters import R_TOWER, check_params, error
from .reduction import equivalent_rotor_column

_GROUPS = (("tower.bend_y", "tower SS"), ("tower.bend_z", "tower FA"))


def _coordinate_group(name: str) -> tuple[str, str]:
    """(group, kind) of a coordinate name (or a multi-blade coordinate ``<blade coord>@<kind>``)
    for labelling modes: tower SS/FA k, rotor X/Z, flap/edge k [collective | cyclic | …]."""
    for prefix, label in _GROUPS:
        if name.startswith(prefix):
            return f"{label} {name[len(prefix):]}", ""
    if name == "shaft_x":
        return "rotor X", ""
    if name == "shaft_z":
        return "rotor Z", ""
    if name.startswith("blade"):
        coord, _, kind = name.partition("@")
        mode = coord.split(".", 1)[1]
        family = "flap" if mode.startswith("bend_z") else "edge"
        number = mode[len(mode.rstrip("0123456789")):]
        if kind == "":
            return f"{family} {number}", ""
        if kind == "0":
            return f"{family} {number} collective", ""
        if kind == "d":
            return f"{family} {number} differential", ""
        harmonic = kind[:-1]
        return f"{family} {number} cyclic{'' if harmonic == '1' else harmonic}", kind
    return name, ""


def _whirl_sense(cos_part: complex, sin_part: complex) -> str:
    """FW when the pattern (cos, sin) = Re{(a, b)·e^{iωt}} turns with the rotor, BW against it;
    "" when it is not close to circular (|b/a| outside 0.2…5)."""
    if abs(cos_part) == 0 or not 0.2 <= abs(sin_part / cos_part) <= 5.0:
        return ""
    return " FW" if (sin_part / cos_part).imag < 0 else " BW"


def label_modes(md, mass: np.ndarray) -> list[str]:
    """A label per mode: the coordinate group with the largest share of kinetic energy
    ``|x_i|²·M_ii`` (tower SS/FA k, rotor X/Z, flap/edge k collective/cyclic). The rotor's X and Z
    together make a whirl and a blade DOF's cosine and sine parts a cyclic mode; when both
    parts are comparable the label gets FW (forward: the pattern turns with the rotor, from Z
    towards X) or BW (backward) from their phase."""
    weights = np.clip(np.diag(mass), 0.0, None)
    groups = [_coordinate_group(n) for n in md.names]
    labels = []
    for k in range(len(md)):
        x = md.shapes[:, k]
        share: dict[str, float] = {}
        for (g, _), xi, w in zip(groups, x, weights):
            share[g] = share.get(g, 0.0) + abs(xi) ** 2 * w
        best = max(share, key=share.get)
        label = best
        if best in ("rotor X", "rotor Z") and "shaft_x" in md.names and "shaft_z" in md.names:
            sense = _whirl_sense(x[md.names.index("shaft_z")], x[md.names.index("shaft_x")])
            label = f"whirl{sense}" if sense else best
        elif " cyclic" in best:
            idx = [i for i, (g, _) in enumerate(groups) if g == best]
            a = sum(x[i] for i in idx if groups[i][1].endswith("c"))
            b = sum(x[i] for i in idx if groups[i][1].endswith("s"))
            label += _whirl_sense(a, b)
        labels.append(label)
    return labels


def standstill(params: dict | None = None, *, damping: bool = True):
    """Linear model and modes at standstill (rotor locked, e = 0, base at rest): returns
    ``(compiled model, LinearModel, Modes, labels)``. With three or more flexible blades the
    modes are those of the same matrix in multi-blade coordinates (at Ω = 0 a change of
    coordinates only), so that blade modes are labelled collective or cyclic."""
    over = {"lock_rotor": 1, "omega0": 0.0, "e": 0.0}
    if not damping:
        over.update(zeta_tower=0.0, zeta_blade=0.0, b2=0.0)
    p = check_params({**(params or {}), **over})
    cm = compiled(p, "runup")
    lin = linearize(cm)
    if p["blades"] >= 3 and not p["rigid_blades"]:
        mbc = mbc_transform(lin, _blade_coordinate_indices(lin, p["blades"]), 0.0, 0.0)
        md = modes(mbc)
        return cm, lin, md, label_modes(md, mbc.mass)
    md = modes(lin)
    return cm, lin, md, label_modes(md, lin.mass)


def component_frequencies(params: dict | None = None) -> dict:
    """Frequencies [rad/s] of the components as beam finite elements, independent of the
    multibody model:

    - ``tower_fore_aft``: the tube (``tower_elements``) clamped, with the top mass m* + m2 and
      the gondola's and rotor's rotary inertia at the top (the rotor rigid on the gondola);
    - ``tower_side_side``: the same tube with the gondola on top and the rotor mass m2 on a
      spring c2 along X at the top (the turbine's shaft), rotor and gondola rotary inertia at
      the top; the lowest three of that system;
    - ``rotor_vertical``: ``√(c2/m2)`` (the rotor on the shaft along Z, the tube axially rigid);
    - ``blade_flap``, ``blade_edge``: the blade clamped at its root, not spinning.
    """
    p = check_params(params or {})
    sec = tube_section(p["D0"], p["D1"], p["E"], p["rho"])
    rotor = rotor_properties(p)
    J_world = np.diag([p["J_gondola_x"], p["J_gondola_y"], p["J_gondola_z"]]) \
        + rotor["rotor_inertia"]
    J_tower = R_TOWER.T @ J_world @ R_TOWER
    J_tower = 0.5 * (J_tower + J_tower.T)

    def fe(top_mass: float):
        return beam_fe(p["L"], EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                       rhoJ=sec.rhoJ, n_elements=p["tower_elements"], rhoIy=sec.rhoI,
                       rhoIz=sec.rhoI, rotary_inertia=False, point_masses={-1: top_mass},
                       point_inertias={-1: J_tower})

    fa = modal_reduction(fe(p["m_gondola"] + p["m2"]), modes={"bend_z": 3})
    ss_fe = fe(p["m_gondola"])
    free = ss_fe.free_dofs
    top_y = 6 * (ss_fe.n_nodes - 1) + 1  # tower body y = world X
    fam = np.isin(free % 6, (1, 5))  # bend_y family: uy, θz
    dofs = free[fam]
    K = ss_fe.K[np.ix_(dofs, dofs)]
    M = ss_fe.M_lumped[np.ix_(dofs, dofs)]
    n = dofs.size
    Ka = np.zeros((n + 1, n + 1))
    Ma = np.zeros((n + 1, n + 1))
    Ka[:n, :n] = K
    Ma[:n, :n] = M
    j = int(np.flatnonzero(dofs == top_y)[0])
    Ka[j, j] += p["c2"]
    Ka[n, n] = p["c2"]
    Ka[j, n] = Ka[n, j] = -p["c2"]
    Ma[n, n] = p["m2"]
    lam = scipy.linalg.eigh(Ka, Ma, eigvals_only=True)
    out = {
        "tower_fore_aft": fa.frequencies.tolist(),
        "tower_side_side": np.sqrt(np.clip(lam[:3], 0.0, None)).tolist(),
        "rotor_vertical": math.sqrt(p["c2"] / p["m2"]),
    }
    if p["blades"]:
        blade = beam_modes(p["blade_length"], EA=p["blade_EA"], EIy=p["blade_EI_flap"],
                           EIz=p["blade_EI_edge"], GJ=p["blade_GJ"], rhoA=p["blade_rhoA"],
                           rhoJ=p["blade_rhoJ"], n_elements=p["blade_elements"],
                           modes={"bend_z": 2, "bend_y": 2})
        out["blade_flap"] = [float(blade.frequencies[blade.mode_index(f"bend_z{k}")])
                             for k in (1, 2)]
        out["blade_edge"] = [float(blade.frequencies[blade.mode_index(f"bend_y{k}")])
                             for k in (1, 2)]
    return out


def _blade_coordinate_indices(lin, n_blades: int) -> list[list[int]]:
    groups = []
    for k in range(1, n_blades + 1):
        groups.append([i for i, c in enumerate(lin.coord_names) if c.startswith(f"blade{k}.")])
    return groups


def campbell(params: dict | None = None, speeds=None, n_azimuth: int = 6) -> dict:
    """Campbell diagram: modes in multi-blade coordinates against the rotor speed.

    At each speed Ω [rad/s] (default 0…30 rad/s) the rotor angle is prescribed at constant
    speed (e = 0), the model is linearized (``mbs.analysis.linearize``) at ``n_azimuth``
    azimuths over a blade passage 2π/N, transformed to multi-blade coordinates and averaged
    (Bir 2008); the modes of the averaged matrix are tracked from speed to speed by MAC and
    labelled.
    Returns ``speeds``, ``omega`` (n_speeds × n_modes) [rad/s], ``damping_ratio`` and
    ``labels`` (per tracked mode: its most frequent label where Ω > 0) and
    ``labels_per_speed``.
    """
    p = check_params({**(params or {}), "lock_rotor": 1, "omega0": 0.0, "e": 0.0})
    nb = p["blades"]
    if nb < 3 or p["rigid_blades"]:
        raise error("the Campbell diagram in multi-blade coordinates needs at least 3 "
                    f"flexible blades; got blades={nb}, rigid_blades={p['rigid_blades']}")
    speeds = np.linspace(0.0, 30.0, 16) if speeds is None else np.asarray(speeds, dtype=float)
    cm = compiled(p, "runup")
    steps = []
    weight = None
    for om in speeds:
        mbcs = []
        for j in range(n_azimuth):
            psi = 2.0 * math.pi * j / (n_azimuth * nb)
            lin = linearize(cm, prescribed={"rotor_angle": (psi, om, 0.0)})
            mbcs.append(mbc_transform(lin, _blade_coordinate_indices(lin, nb), psi, om))
        avg = mbc_average(mbcs)
        if weight is None:  # kinetic-energy weights of the coordinates, for the MAC
            weight = np.clip(np.diag(avg.mass), 0.0, None)
        md = modes(avg)
        steps.append((md, label_modes(md, avg.mass)))
    counts = {len(md) for md, _ in steps}
    if len(counts) != 1:
        raise error(f"campbell: the number of modes changes along the sweep ({counts})")
    perms = track_modes([md.shapes for md, _ in steps], weight=weight)
    omega = np.array([md.omega[pm] for (md, _), pm in zip(steps, perms)])
    zeta = np.array([md.damping_ratio[pm] for (md, _), pm in zip(steps, perms)])
    labels_each = [[lab[i] for i in pm] for (_, lab), pm in zip(steps, perms)]
    labels = []
    for k in range(omega.shape[1]):
        # the most frequent label where the rotor turns (at rest FW and BW are one pair)
        seq = [row[k] for row, om in zip(labels_each, speeds) if om > 0.0] \
            or [row[k] for row in labels_each]
        labels.append(max(sorted(set(seq)), key=seq.count))
    return {"speeds": speeds.tolist(), "omega": omega.tolist(), "damping_ratio": zeta.tolist(),
            "labels": labels, "labels_per_speed": labels_each}


def ground_frf(params: dict | None = None, omegas=None) -> dict:
    """Frequency responses at standstill (rotor locked) from the ground acceleration along X
    (input ``ground.x``, [m/s²]) to the tower-top displacement along X relative to the base
    [m per m/s²], the base shear along X [N per m/s²] and the overturning moment about Y
    [N·m per m/s²]: ``H(iω) = C·(iωI − A)⁻¹·B + D`` of the linearized model. At ω → 0 the base
    shear tends to the total mass (the structure follows the base)."""
    cm, lin, md, labels = standstill(params)
    omegas = np.linspace(0.5, 60.0, 600) if omegas is None else np.asarray(omegas, dtype=float)
    tower = cm.flexible["tower"]
    top = R_TOWER @ tower.phi[-1]
    C_top = lin.output_matrix({f"tower.{mn}": top[0, i]
                               for i, mn in enumerate(tower.mode_names)})
    u = lin.input_index("ground.x")
    iry = lin.input_index("ground.ry")
    C = np.vstack([C_top, lin.C_reaction[u], lin.C_reaction[iry]])
    D = np.array([[0.0], [lin.D_reaction[u, u]], [lin.D_reaction[iry, u]]])
    H = frequency_response(lin.A, lin.B[:, [u]], C, D, omegas)[:, :, 0]
    total = float(cm.arrays.mass.sum())
    return {"omega": omegas, "tower_top": H[:, 0], "base_shear": H[:, 1],
            "overturning_moment": H[:, 2], "total_mass": total,
            "static_shear": complex(frequency_response(lin.A, lin.B[:, [u]], C, D, [0.0])
                                    [0, 1, 0]).real}


def analytic(params: dict) -> dict:
    """Linear analysis for ``mbs analytic wind_turbine``: standstill modes (labelled) beside the
    component finite-element frequencies, the equivalent Fig. 1c data and its ω1…ω3, and a
    Campbell diagram (three or more flexible blades)."""
    p = check_params(params)
    cm, lin, md, labels = standstill(p)
    eq = equivalent_rotor_column(p)
    e = eq["params"]
    K = np.array([[e["c1"] + e["c2"], -e["c2"]], [-e["c2"], e["c2"]]])
    w12 = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([e["m1"], e["m2"]]), K)).real))
    out = {
        "n_dof": cm.n_dof,
        "free_coordinates": lin.coord_names,
        "standstill": [{"label": lab, "omega": float(w), "frequency_hz": float(w / 2 / np.pi),
                        "damping_ratio": float(z)}
                       for lab, w, z in zip(labels, md.omega, md.damping_ratio)],
        "components": component_frequencies(p),
        "equivalent_rotor_column": {**{k: v for k, v in eq.items() if k != "params"},
                                    "params": e,
                                    "omega": [float(w12[0]), float(w12[1]),
                                              math.sqrt(e["c2"] / e["m2"])],
                                    "omega_1": rc.omega1(e)},
    }
    if p["blades"] >= 3 and not p["rigid_blades"]:
        out["campbell"] = campbell(p)
    return out


def format_analytic(result: dict) -> str:
    """Human-readable text of :func:`analytic`."""
    lines = [f"wind_turbine linear analysis ({result['n_dof']} coordinates)",
             "", "Standstill modes (rotor locked, e = 0):",
             f"  {'mode':<28} {'ω [rad/s]':>10} {'f [Hz]':>8} {'ζ':>8}"]
    for m in result["standstill"]:
        lines.append(f"  {m['label']:<28} {m['omega']:10.3f} {m['frequency_hz']:8.3f} "
                     f"{m['damping_ratio']:8.4f}")
    c = result["components"]
    lines += ["", "Component finite-element frequencies [rad/s]:",
              "  tower fore-aft with top mass: "
              f"{', '.join(f'{w:.3f}' for w in c['tower_fore_aft'])}",
              "  tower side-side with gondola and rotor on the shaft spring: "
              f"{', '.join(f'{w:.3f}' for w in c['tower_side_side'])}",
              f"  rotor on the shaft, vertical: {c['rotor_vertical']:.3f}"]
    if "blade_flap" in c:
        lines.append(f"  blade clamped: flap {c['blade_flap'][0]:.3f}, {c['blade_flap'][1]:.3f}; "
                     f"edge {c['blade_edge'][0]:.3f}, {c['blade_edge'][1]:.3f}")
    e = result["equivalent_rotor_column"]
    ep = e["params"]
    lines += ["", "Equivalent Fig. 1c system (first side-side tower mode):",
              f"  m1 = {ep['m1']:.1f} kg (m_r = {e['m_r']:.1f} kg), c1 = {ep['c1']:.5g} N/m, "
              f"b1 = {ep['b1']:.5g} N·s/m; omega = "
              f"{', '.join(f'{w:.3f}' for w in e['omega'])} rad/s"]
    if "campbell" in result:
        cb = result["campbell"]
        sp = cb["speeds"]
        lines += ["", f"Campbell diagram, ω [rad/s] at Ω = {sp[0]:g} … {sp[-1]:g} rad/s:"]
        om = np.array(cb["omega"])
        for k, lab in enumerate(cb["labels"]):
            lines.append(f"  {lab:<28} {om[0, k]:9.3f} → {om[-1, k]:9.3f}")
    return "\n".join(lines)
