"""Linear analysis of the NREL 5-MW: the standstill modes labelled as the NREL report's
Table 9-1, the tower with the rotor–nacelle assembly as one rigid body, the clamped blade, a
Campbell diagram 0–15 rpm, and the text of ``mbs analytic nrel_5mw``."""

from __future__ import annotations

import math

import numpy as np
import scipy.optimize

import mbs
from mbs.analysis.equilibrium import linearize_at_equilibrium
from mbs.analysis.labels import BladeCoordinates, label_modes, ordinal
from mbs.analysis.linearize import linearize, mac, mbc_average, mbc_transform, modes

from .assembly import compiled
from .parameters import check_params
from .structure import (
    R_TOWER,
    beams,
    blade_beam,
    damped_body,
    elastodyn,
    geometry,
    gravity,
    rna_properties,
    tower_damping,
)

#: Table 9-1 of NREL/TP-500-38060: full-system natural frequencies at standstill [Hz], FAST and
#: ADAMS, in the report's order and words.
TABLE_9_1: dict[str, tuple[float, float]] = {
    "1st tower fore-aft": (0.3240, 0.3195),
    "1st tower side-to-side": (0.3120, 0.3164),
    "1st drivetrain torsion": (0.6205, 0.6094),
    "1st blade asymmetric flapwise yaw": (0.6664, 0.6296),
    "1st blade asymmetric flapwise pitch": (0.6675, 0.6686),
    "1st blade collective flap": (0.6993, 0.7019),
    "1st blade asymmetric edgewise pitch": (1.0793, 1.0740),
    "1st blade asymmetric edgewise yaw": (1.0898, 1.0877),
    "2nd blade asymmetric flapwise yaw": (1.9337, 1.6507),
    "2nd blade asymmetric flapwise pitch": (1.9223, 1.8558),
    "2nd blade collective flap": (2.0205, 1.9601),
    "2nd tower fore-aft": (2.9003, 2.8590),
    "2nd tower side-to-side": (2.9361, 2.9408),
}

#: Coordinate groups of the labels: fore–aft is the tower's body z (world x), side-to-side
#: its body y (world y); the drivetrain is the shaft's torsion.
GROUPS = {"tower fore-aft": ["tower.bend_z*"], "tower side-to-side": ["tower.bend_y*"],
          "drivetrain torsion": ["drivetrain"]}


def _blade_coordinates(names: list[str]) -> BladeCoordinates:
    """The blades' coordinates in the order of blade 1, with their families: ``bend_z<k>`` is
    flap k, ``bend_y<k>`` edge k."""
    n_blades = len({c.split(".")[0] for c in names if c.startswith("blade")})
    first = [c.split(".", 1)[1] for c in names if c.startswith("blade1.")]
    families = [("flap" if c.startswith("bend_z") else "edge",
                 int(c[len(c.rstrip("0123456789")):])) for c in first]
    return BladeCoordinates(names=[[f"blade{k + 1}.{c}" for c in first]
                                   for k in range(n_blades)], families=families)


def report_name(label) -> str:
    """The report's words for a mode label of :func:`mbs.analysis.labels.label_modes`:
    ``"1st blade asymmetric flap yaw"`` → ``"1st blade asymmetric flapwise yaw"``, the
    collective blade modes ``"… blade collective flap"`` / ``"… collective edgewise"``."""
    ordinal = label.label.split(" ", 1)[0]
    if label.group.startswith("blade "):
        family = label.group.split()[1]
        if label.kind == "asymmetric":
            return f"{ordinal} blade asymmetric {family}wise {label.direction}"
        if label.kind == "collective":
            return f"{ordinal} blade collective {'flap' if family == 'flap' else 'edgewise'}"
        return f"{ordinal} blade {label.kind} {family}wise"
    return label.label


def standstill(params: dict | None = None):
    """The parked turbine (generator locked) linearized at its static equilibrium under
    gravity: returns ``(compiled model, LinearModel, Modes, report names)``."""
    p = check_params({**(params or {}), "generator_locked": 1, "omega0": 0.0})
    cm = compiled(p, "decay")
    lin = linearize_at_equilibrium(cm)
    md = modes(lin)
    labels = label_modes(lin, md, GROUPS, blades=_blade_coordinates(lin.coord_names))
    return cm, lin, md, [report_name(lab) for lab in labels]


def table_modes(params: dict | None = None) -> dict:
    """The standstill modes as ``{"modes": [{"label", "f_Hz", "fast_Hz", "adams_Hz",
    "error"}], "other_modes": [...]}``: the 13 rows of Table 9-1 found among the labels (in the
    table's order), the rest under ``other_modes``. ``error`` is the relative difference to the
    nearer of FAST and ADAMS."""
    _, _, md, names = standstill(params)
    rows, other = [], []
    for name, f, z in zip(names, md.frequency, md.damping_ratio):
        entry = {"label": name, "f_Hz": float(f), "damping_ratio": float(z)}
        if name in TABLE_9_1 and name not in {r["label"] for r in rows}:
            fast, adams = TABLE_9_1[name]
            entry.update(fast_Hz=fast, adams_Hz=adams,
                         error=float(min(f / fast - 1.0, f / adams - 1.0, key=abs)))
            rows.append(entry)
        else:
            other.append(entry)
    order = list(TABLE_9_1)
    rows.sort(key=lambda r: order.index(r["label"]))
    return {"modes": rows, "other_modes": other,
            "missing": [n for n in order if n not in {r["label"] for r in rows}]}


def tower_rna(params: dict | None = None) -> dict:
    """First fore–aft and side-to-side frequencies [Hz] of the tower carrying the whole
    rotor–nacelle assembly as one rigid body on its top, fixed base, gravity on unless
    ``gravity=0`` (the P-delta of the assembly's 350 t through the tower's geometric stiffening
    from carried loads)."""
    p = check_params(params or {})
    main = elastodyn()
    blade, tower = beams(main, p)
    m = mbs.Model("nrel_5mw tower and RNA", gravity=gravity(main, p["gravity"]))
    m.add_flexible_body("tower", damped_body("tower", tower, tower_damping(main, tower)),
                        orientation=R_TOWER)
    mass, com, inertia = rna_properties(main, blade)
    m.add_body("rna", mass=mass, com=com, inertia=inertia, parent="tower",
               node=tower.n_nodes - 1, orientation=R_TOWER.T)
    lin = linearize_at_equilibrium(m.compile())
    md = modes(lin)
    labels = label_modes(lin, md, {k: v for k, v in GROUPS.items() if k.startswith("tower")})
    out = {}
    for lab, f in zip(labels, md.frequency):
        key = {"1st tower fore-aft": "fore_aft_1", "1st tower side-to-side": "side_side_1",
               "2nd tower fore-aft": "fore_aft_2",
               "2nd tower side-to-side": "side_side_2"}.get(lab.label)
        if key and key not in out:
            out[key] = float(f)
    out["rna_mass_kg"] = float(mass)
    return out


def blade(params: dict | None = None) -> dict:
    """One blade clamped at its root, not rotating, structural twist included: its first and
    second flapwise and first edgewise frequencies [Hz] (the beam finite elements' modes)."""
    p = check_params(params or {})
    beam = blade_beam(elastodyn(), max(p["blade_flap_modes"], 2), max(p["blade_edge_modes"], 1),
                      p["blade_elements"])
    f = dict(zip(beam.mode_names, beam.frequencies / (2.0 * math.pi)))
    mass = float(beam.masses.sum())
    return {"flap_1": float(f["bend_z1"]), "flap_2": float(f["bend_z2"]),
            "edge_1": float(f["bend_y1"]), "mass_kg": mass}


def _campbell_names(labels, frequencies) -> list[str]:
    """Names of the modes at rest (the start of the Campbell diagram). A blade mode is named
    by its family and multi-blade kind (from its energy shares) and numbered by frequency within
    them: turning,
    the two asymmetric modes of each order are a backward and a forward whirl in the fixed frame
    (``f ∓ Ω``), the lower named BW, the higher FW (the standstill's pitch and yaw); the modes
    of one family mix as the speed stiffens them, so their numbers follow the frequencies, not
    the larger share. Other modes keep their labels."""
    out = [report_name(lab) for lab in labels]
    ranked: dict[tuple[str, str], list[int]] = {}
    for i, lab in enumerate(labels):
        if lab.group.startswith("blade ") and lab.kind in ("collective", "asymmetric"):
            ranked.setdefault((lab.group.split()[1], lab.kind), []).append(i)
    for (family, kind), idx in ranked.items():
        idx = sorted(idx, key=lambda i: frequencies[i])
        for rank, i in enumerate(idx):
            if kind == "collective":
                word = "flap" if family == "flap" else "edgewise"
                out[i] = f"{ordinal(rank + 1)} blade collective {word}"
            else:
                sense = ("BW", "FW")[rank % 2]
                out[i] = f"{ordinal(rank // 2 + 1)} blade asymmetric {family}wise {sense}"
    return out


def campbell(params: dict | None = None, rpm=None, n_azimuth: int = 6) -> dict:
    """Campbell diagram 0–15 rpm: at each rotor speed the generator turns at that constant
    speed (the drivetrain and the structure free, gravity off: its 1P forcing is not a
    stiffness), the model is linearized at ``n_azimuth`` azimuths over a blade passage,
    transformed to multi-blade coordinates and averaged (Bir 2008). The modes of each speed are
    labelled by their energy shares (:func:`_campbell_names`); from one speed to the next each
    mode keeps its name by an assignment that weighs a change of that label, of shape
    (1 − MAC) and of frequency, so that names follow modes through crossings and veerings
    (where two modes share their energy the label alone is ambiguous). Returns ``rpm``, ``modes``
    ({label: frequencies [Hz] per speed}) and ``damping_ratio`` likewise."""
    p = check_params({**(params or {}), "generator_locked": 1, "gravity": 0})
    rpm = np.linspace(0.0, 15.0, 16) if rpm is None else np.asarray(rpm, dtype=float)
    cm = compiled(p, "decay")
    n_blades = geometry(elastodyn()).num_blades
    blades = _blade_coordinates(list(cm.v_names))
    names: list[str] = []
    prev = None
    freq: dict[str, list] = {}
    zeta: dict[str, list] = {}
    for k, r in enumerate(rpm):
        om = r * 2.0 * math.pi / 60.0
        mbcs = []
        for j in range(n_azimuth):
            psi = 2.0 * math.pi * j / (n_azimuth * n_blades)
            lin = linearize(cm, prescribed={"generator": (psi, om, 0.0)})
            idx = [[lin.coord_names.index(c) for c in group] for group in blades.names]
            mbcs.append(mbc_transform(lin, idx, psi, om))
        avg = mbc_average(mbcs)
        md = modes(avg)
        own = _campbell_names(label_modes(avg, md, GROUPS, blades=blades), md.frequency)
        if prev is None:
            names = own
        else:
            shapes, f_prev = prev
            differs = np.array([[a != b for b in own] for a in names], dtype=float)
            cost = differs + (1.0 - mac(shapes, md.shapes, avg.mass)) \
                + 5.0 * np.abs(f_prev[:, None] - md.frequency[None, :]) / f_prev[:, None]
            rows, cols = scipy.optimize.linear_sum_assignment(cost)
            carried = list(own)
            for r_, c_ in zip(rows, cols):
                carried[c_] = names[r_]
            names = carried
        prev = (md.shapes, md.frequency)
        for name, f, z in zip(names, md.frequency, md.damping_ratio):
            freq.setdefault(name, [None] * rpm.size)[k] = float(f)
            zeta.setdefault(name, [None] * rpm.size)[k] = float(z)
    return {"rpm": rpm.tolist(), "modes": freq, "damping_ratio": zeta}


def analytic(params: dict) -> dict:
    """``mbs analytic nrel_5mw``: the standstill modes against Table 9-1 (``modes``), the
    tower with the rigid rotor–nacelle assembly (``tower_rna``) and the clamped blade
    (``blade``)."""
    p = check_params(params)
    table = table_modes(p)
    return {"modes": table["modes"], "other_modes": table["other_modes"],
            "missing_rows": table["missing"], "tower_rna": tower_rna(p), "blade": blade(p)}


def format_analytic(result: dict) -> str:
    """Human-readable text of :func:`analytic`."""
    lines = ["NREL 5-MW, standstill (generator locked, gravity on, at the static equilibrium)",
             f"  {'mode':<40} {'mbs [Hz]':>9} {'FAST':>8} {'ADAMS':>8} {'Δ nearer':>9}"]
    for m in result["modes"]:
        lines.append(f"  {m['label']:<40} {m['f_Hz']:9.4f} {m['fast_Hz']:8.4f} "
                     f"{m['adams_Hz']:8.4f} {100 * m['error']:+8.2f} %")
    for m in result["other_modes"]:
        lines.append(f"  {m['label']:<40} {m['f_Hz']:9.4f}")
    if result["missing_rows"]:
        lines.append(f"  not found: {', '.join(result['missing_rows'])}")
    t, b = result["tower_rna"], result["blade"]
    lines += ["", "Tower with the rotor–nacelle assembly as one rigid body "
                  f"({t['rna_mass_kg'] / 1e3:.1f} t), fixed base, gravity on:",
              f"  1st fore-aft {t['fore_aft_1']:.4f} Hz, 1st side-to-side "
              f"{t['side_side_1']:.4f} Hz",
              f"Blade clamped at its root, not rotating ({b['mass_kg']:.0f} kg): flap "
              f"{b['flap_1']:.4f}, {b['flap_2']:.4f} Hz; edge {b['edge_1']:.4f} Hz"]
    return "\n".join(lines)
