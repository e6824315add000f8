"""The wind power generator (models/wind_turbine/): rotor mass budget, reduction to the
analytical Fig. 1c system (rotor_column), standstill frequencies against the component finite
elements, momentum balance under the earthquake, scenarios, the CLI and parameter errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.linalg

import mbs
from mbs.core.entry import evaluate
from mbs.core.kernels import kinematics
from mbs.models import rotor_column as rc
from mbs.models import wind_turbine as wt

#: The reduced turbine: rigid blades, one tower mode (side–side, X), the rotor on its shaft.
REDUCED = {"rigid_blades": 1, "tower_modes": 1, "tower_fore_aft": 0}


@pytest.mark.parametrize("params", [{}, {"rigid_blades": 1}, {"blades": 0}, {"blades": 4}])
def test_rotor_keeps_the_papers_mass_and_polar_inertia(params):
    """Hub plus blades weigh m2 = 1600 kg and turn with J_C = 100 kg·m² about the shaft: the
    spin entry of the compiled mass matrix at rest, and the sum of the rotor's body masses."""
    cm = wt.compiled(params)
    ws = cm.new_workspace()
    evaluate(cm, ws, 0.0, cm.q0, cm.v0, terms_only=True)
    i = cm.v_index("rotor_angle")
    assert ws.M[i, i] == pytest.approx(100.0, rel=1e-12)
    rotor = [b for b in cm.body_names if b == "hub" or b.startswith("blade")]
    total = sum(cm.arrays.mass[cm.body_index(b)] for b in rotor)
    assert total == pytest.approx(1600.0, rel=1e-12)
    assert len(rotor) == 1 + params.get("blades", 3)


def test_blade_data_are_the_documented_small_blade():
    rp = wt.rotor_properties({})
    assert rp["blade_mass"] == pytest.approx(12.0)  # 6 kg/m × 2 m
    # J_b = Σ m_k (r_h + x_k)² + J_k,zz: the uniform rod's m(r_h² + r_h·L + L²/3) = 22.75 plus
    # the lumped nodes' excess (half masses at the ends) and rotary inertia
    assert 22.75 < rp["blade_polar"] < 23.0
    assert rp["hub_polar"] == pytest.approx(100.0 - 3 * rp["blade_polar"], rel=1e-12)
    assert np.abs(rp["rotor_com"]).max() < 1e-15  # three blades at 120°: balanced


def undamped_fig1c_frequencies(p: dict) -> np.ndarray:
    """ω1, ω2 (the 2×2 determinant of Eq. 4) and ω3 = √(c2/m2) of the Fig. 1c system."""
    K = np.array([[p["c1"] + p["c2"], -p["c2"]], [-p["c2"], p["c2"]]])
    lam = scipy.linalg.eigh(K, np.diag([p["m1"], p["m2"]]), eigvals_only=True)
    return np.sort(np.r_[np.sqrt(lam), np.sqrt(p["c2"] / p["m2"])])


def test_reduced_turbine_has_the_frequencies_of_the_equivalent_fig1c_system():
    """Rigid blades, one side–side tower mode, the rotor on its lateral springs: the
    linearized turbine (standstill, rotor locked) has the frequencies of rotor_column with
    m1 = m_r + m* + (J_gy + J_C)·(ψ/φ)² and c1 = K_e/φ² (equivalent_rotor_column), undamped to
    1e-8, and with the modal tower damping and the relative shaft damper the same complex
    eigenvalues as the hand-written 3-DOF system M·q̈ + C·q̇ + K·q = 0 (absolute coordinates)."""
    undamped = {**REDUCED, "zeta_tower": 0.0, "b2": 0.0}
    cm, lin, md, labels = wt.standstill(undamped)
    assert lin.coord_names == ["tower.bend_y1", "shaft_x", "shaft_z"]
    eq = wt.equivalent_rotor_column(undamped)["params"]
    ref = undamped_fig1c_frequencies(eq)
    assert np.abs(md.omega / ref - 1.0).max() < 1e-8, (md.omega, ref)
    # the equivalence itself: ω1 of rotor_column's own formula
    assert rc.omega1(eq) == pytest.approx(ref[0], rel=1e-12)

    cm, lin, md, labels = wt.standstill(REDUCED)
    e = wt.equivalent_rotor_column(REDUCED)
    p, b2 = e["params"], e["shaft_damping"]
    M = np.diag([p["m1"], p["m2"], p["m2"]])
    K = np.array([[p["c1"] + p["c2"], -p["c2"], 0], [-p["c2"], p["c2"], 0], [0, 0, p["c2"]]])
    C = np.array([[p["b1"] + b2, -b2, 0], [-b2, b2, 0], [0, 0, b2]])
    A = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    assert np.abs(md.eigenvalues - lam).max() < 1e-7 * np.abs(lam).max()
    # ζ_tower is the damping ratio of the tower mode with the top mass rigid (frequency ω_L,
    # modal mass 1/φ² at the top): b1 = 2·ζ·ω_L/φ²
    beam = wt.tower_beam(REDUCED)
    w_loaded = beam.frequencies[beam.mode_index("bend_y1")]
    assert p["b1"] == pytest.approx(2 * 0.015 * w_loaded / e["phi_top"] ** 2, rel=1e-12)


def test_reduced_turbine_runs_up_like_rotor_column():
    """The run-up from rest under M_d − M_c: the rotor's absolute speed (the spin relative to
    the gondola plus the tower top's rotation about Y, ψ_top·η̇) follows rotor_column's q4' to
    1e-4 rad/s over 20 s, and both pass ω1 at the same output time. What remains different: the
    turbine's drive reacts on the gondola (a top moment that shifts q1 by ~1e-5 m), and its
    spin coordinate is relative to the tilting gondola (ψ_top·η̇ ≈ 1e-3 rad/s)."""
    cm = wt.compiled(REDUCED, "runup")
    opts = {"dt_out": 0.02, "rtol": 1e-9, "atol": 1e-11}
    rt = mbs.simulate(cm, 20.0, **opts)
    rr = mbs.simulate(wt.reduced_model(REDUCED), 20.0, **opts)
    assert rt.success and rr.success
    tower = cm.flexible["tower"]
    psi = (wt.R_TOWER @ tower.psi[-1])[1, 0]
    phi = (wt.R_TOWER @ tower.phi[-1])[0, 0]
    om_abs = rt.coord("rotor_angle", 1) + psi * rt.coord("tower.bend_y1", 1)
    om_ref = rr.coord("q4", 1)
    assert om_ref[-1] == pytest.approx(22.0, abs=0.1)
    assert np.abs(om_abs - om_ref).max() < 1e-4
    assert np.abs(rt.coord("rotor_angle", 1) - om_ref).max() < 3e-3
    w1 = rc.omega1(wt.equivalent_rotor_column(REDUCED)["params"])
    assert rt.t[np.argmax(om_abs > w1)] == rr.t[np.argmax(om_ref > w1)]
    q1 = phi * rt.coord("tower.bend_y1")
    assert np.abs(q1 - rr.coord("q1")).max() < 0.05 * np.abs(rr.coord("q1")).max()
    assert np.abs(q1 + rt.coord("shaft_x") - rr.coord("q2")).max() \
        < 0.01 * np.abs(rr.coord("q2")).max()
    # the vertical shaft coordinate is the mirror of q3 (spin about +Y turns Z towards X)
    assert np.abs(-rt.coord("shaft_z") - rr.coord("q3")).max() \
        < 1e-3 * np.abs(rr.coord("q3")).max()


def test_standstill_frequencies_against_the_component_finite_elements():
    """Undamped standstill modes of the full turbine (flexible blades, two tower modes per
    direction) against the components as beam finite elements, each within the stated
    tolerance and its reason (docs/wind_turbine.md, table "standstill")."""
    cm, lin, md, labels = wt.standstill({}, damping=False)
    comp = wt.component_frequencies({})
    w = dict(zip(labels, md.omega))
    by = {}
    for lab, om in zip(labels, md.omega):
        by.setdefault(lab, []).append(om)

    def close(value, ref, tol):
        assert abs(value / ref - 1.0) < tol, (value, ref)

    # side–side: the reference carries the same top mass and the rotor on the shaft spring;
    # the remaining difference is the two-mode Ritz basis (computed with 3.9 t rigid on top)
    close(w["rotor X"], comp["tower_side_side"][0], 3e-4)
    close(w["tower SS 1"], comp["tower_side_side"][1], 1e-4)
    close(w["tower SS 2"], comp["tower_side_side"][2], 2e-3)
    # fore–aft: the Ritz basis is exact for the rigid top mass; the overhung rotor tilts on
    # its vertical spring instead of riding rigidly, the blades flap
    close(w["tower FA 1"], comp["tower_fore_aft"][0], 5e-4)
    close(w["tower FA 2"], comp["tower_fore_aft"][1], 2e-3)
    close(w["rotor Z"], comp["rotor_vertical"], 3e-3)
    # blades: the cyclic flap pair is the clamped blade (the hub barely moves); the collective
    # flap couples with the tower fore–aft, the edgewise modes with the hub's motion
    for om in by["flap 1 cyclic"]:
        close(om, comp["blade_flap"][0], 1e-5)
    close(by["flap 1 collective"][0], comp["blade_flap"][0], 5e-3)
    close(by["edge 1 collective"][0], comp["blade_edge"][0], 1e-4)
    for om in by["edge 1 cyclic"]:
        close(om, comp["blade_edge"][0], 5e-3)
    for om in by["flap 2 cyclic"] + by["flap 2 collective"]:
        close(om, comp["blade_flap"][1], 2e-3)


def test_earthquake_momentum_balance_with_the_rotor_locked_and_no_damping():
    """Under the paper's earthquake the reactions of the base (Eq. 13) equal the inertia forces
    of every rigid body's mass centre and every node of the flexible tower and blades (node
    kinematics of mbs.flexible), to 1e-6 of their peaks: the base shear along X is
    Σ m × absolute acceleration, the overturning moment about Y (the reaction of the locked base
    rotation ground.ry) is Σ (r − r_O) × m·a + A·(J·α + ω × J·ω) about the tower root O."""
    params = {"lock_rotor": 1, "zeta_tower": 0.0, "zeta_blade": 0.0, "b2": 0.0}
    cm = wt.compiled(params, "earthquake")
    r = mbs.simulate(cm, 1.5, dt_out=0.01, rtol=1e-10, atol=1e-12)
    assert r.success
    ws = cm.new_workspace()
    a = cm.arrays
    base = cm.body_index("ground_ry")
    shear = np.zeros(r.t.size)
    moment = np.zeros(r.t.size)
    for k in range(r.t.size):
        evaluate(cm, ws, r.t[k], r.q[k], r.qd[k], terms_only=True)
        rO = ws.r[base]
        for b, name in enumerate(cm.body_names):
            acc = ws.J[b] @ r.qdd[k] + ws.gam[b]
            A, om, al = ws.A[b], ws.w[b, 3:6], acc[3:6]
            flex = cm.flexible.get(name)
            if flex is None:
                if a.mass[b] == 0.0:
                    continue
                c = a.com[b]
                f = a.mass[b] * (acc[:3] + A @ (np.cross(al, c) + np.cross(om, np.cross(om, c))))
                Jc = a.inertia_o[b] - a.mass[b] * (c @ c * np.eye(3) - np.outer(c, c))
                shear[k] += f[0]
                moment[k] += (np.cross(ws.r[b] + A @ c - rO, f)
                              + A @ (Jc @ al + np.cross(om, Jc @ om)))[1]
                continue
            ne, ev = a.body_ne[b], a.body_ev[b]
            eta, etad = r.q[k, a.body_eq[b]:a.body_eq[b] + ne], r.qd[k, ev:ev + ne]
            wdot = np.r_[acc, r.qdd[k, ev:ev + ne]]
            for node in range(flex.n_nodes):
                pt = flex.node_point(node, ws.r[b], A, ws.w[b, :3], om, eta, etad)
                f = flex.masses[node] * (pt.L @ wdot + pt.acceleration_vp)
                Jk = flex.inertias[node]
                shear[k] += f[0]
                moment[k] += (np.cross(pt.position - rO, f)
                              + A @ (Jk @ (pt.G @ wdot) + np.cross(om, Jk @ pt.angular_velocity))
                              )[1]
    reaction = r.reaction("ground.x")
    assert np.abs(reaction).max() > 1e5  # a real load: ~24 t shaken at 6 m/s²
    assert np.abs(reaction - shear).max() < 1e-6 * np.abs(reaction).max()
    overturning = r.reaction("ground.ry")
    assert np.abs(overturning).max() > 1e6
    assert np.abs(overturning - moment).max() < 1e-6 * np.abs(overturning).max()
    assert np.abs(r.coord("rotor_angle")).max() == 0.0


def test_ground_frequency_response_static_limit_is_the_total_mass():
    frf = wt.ground_frf({}, omegas=[0.0, 23.4, 27.4])
    assert frf["base_shear"][0].real == pytest.approx(frf["total_mass"], rel=1e-6)
    assert abs(frf["base_shear"][0].imag) < 1e-6 * frf["total_mass"]
    assert frf["total_mass"] == pytest.approx(24053.9, rel=1e-5)  # tube + gondola + rotor
    # quasi-static tower top: displaced against the ground acceleration
    assert frf["tower_top"][0].real < 0
    # resonance of the side–side tower mode amplifies the shear
    assert abs(frf["base_shear"][2]) > 3 * frf["total_mass"]


def test_campbell_diagram_splits_cyclic_blade_modes_by_the_rotor_speed():
    """In multi-blade coordinates the cyclic flap modes sit at ω_flap(Ω) ± Ω about the
    collective (the blades barely couple with the tower), and the collective flap stiffens
    with the spin (Southwell: ω² ≈ ω0² + K·Ω², K > 1.19 with the hub radius)."""
    cb = wt.campbell({}, speeds=[0.0, 20.0], n_azimuth=2)
    om = np.array(cb["omega"])
    lab = cb["labels"]
    col = om[:, lab.index("flap 1 collective")]
    fw = om[:, lab.index("flap 1 cyclic FW")]
    bw = om[:, lab.index("flap 1 cyclic BW")]
    assert fw[1] - bw[1] == pytest.approx(40.0, rel=2e-3)
    assert 0.5 * (fw[1] + bw[1]) == pytest.approx(col[1], rel=2e-3)
    k = (col[1] ** 2 - col[0] ** 2) / 20.0**2
    assert 1.19 < k < 1.6
    assert {"tower SS 1", "tower FA 1", "edge 1 collective", "edge 1 cyclic FW",
            "edge 1 cyclic BW"} <= set(lab)


def test_accelerogram_scenario_reproduces_the_earthquake_law(tmp_path):
    """The paper's law sampled every 1 ms into a text file and run as the accelerogram
    scenario gives the earthquake scenario's base shear to 1e-4 of its peak."""
    from mbs.excitation.accelerogram import Accelerogram

    rec = Accelerogram.paper_cosine(dt=0.001)
    path = tmp_path / "paper.txt"
    path.write_text("time acceleration\n" + "\n".join(f"{t:.6f} {a:.12e}"
                                                     for t, a in zip(rec.t, rec.a)))
    params = {"record": str(path), "rigid_blades": 1}
    runs = {}
    for scenario in ("earthquake", "accelerogram"):
        cm = wt.compiled(params, scenario)
        runs[scenario] = mbs.simulate(cm, 1.0, dt_out=0.01, rtol=1e-9, atol=1e-11)
    ref = runs["earthquake"].reaction("ground.x")
    got = runs["accelerogram"].reaction("ground.x")
    assert np.abs(got - ref).max() < 1e-4 * np.abs(ref).max()


def test_a_record_is_read_once_per_run_and_again_when_it_changes(tmp_path, monkeypatch):
    """build() checks the record and prepare() uses it: one read of the file, not two (a 50 MB
    record took 112 s instead of 52); a rewritten file is read anew."""
    from mbs.excitation import accelerogram
    from mbs.excitation.accelerogram import Accelerogram
    from mbs.models.wind_turbine import parameters

    path = tmp_path / "quake.txt"
    path.write_text("0.0 0.0\n0.01 0.5\n0.02 0.0\n")
    reads = []
    real = Accelerogram.from_text.__func__

    def counted(cls, *args, **kw):
        reads.append(args[0])
        return real(cls, *args, **kw)

    monkeypatch.setattr(Accelerogram, "from_text", classmethod(counted))
    accelerogram._read_cached.cache_clear()
    wt.compiled({"record": str(path), "rigid_blades": 1}, "accelerogram")
    assert len(reads) == 1
    path.write_text("0.0 0.0\n0.01 0.7\n0.02 0.0\n0.03 0.0\n")
    law = parameters.load_record({"record": str(path)})
    assert len(reads) == 2 and law.a.max() == pytest.approx(0.7)


def test_cli_earthquake_writes_every_output(tmp_path):
    """``mbs run wind_turbine --scenario earthquake`` with its defaults: result, summary with
    the key figures, the Fig. 6 plot and the time histories, the viewer."""
    from mbs.app.cli import main

    out = tmp_path / "eq"
    assert main(["run", "wind_turbine", "--scenario", "earthquake", "--out", str(out),
                 "--no-progress"]) == 0
    for name in ("result.npz", "summary.json", "wind_turbine_fig6.png",
                 "wind_turbine_histories.png", "viewer.html"):
        assert (out / name).stat().st_size > 0, name
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == 0 and s["t_end"] == pytest.approx(20.0)
    assert s["omega_final"] == pytest.approx(22.0, abs=0.1)
    assert s["ground_displacement_final"] == pytest.approx(0.4 * 9.81 / np.pi, rel=1e-9)
    assert s["max_base_shear_x"] > 1e5 and s["max_overturning_moment_y"] > 1e6
    r = mbs.Result.load(out / "result.npz")
    assert r.sensors["blade_tip"].shape == (r.t.size, 3, 2)


@pytest.mark.parametrize("params, match", [
    ({"blades": -1}, r"blades must be an integer ≥ 0 \(0: the rotor is a rigid disc\)"),
    ({"blades": 2.5}, r"blades must be an integer"),
    ({"blades": 5}, r"5 blades' polar inertia .* not less than J_C"),
    ({"c2": -1.0}, r"c2 must be ≥ 0"),
    ({"b2": -5.0}, r"b2 must be ≥ 0"),
    ({"E": 0.0}, r"E must be > 0"),
    ({"rigid_blades": 2}, r"rigid_blades must be 0 or 1"),
    ({"tower_modes": 0}, r"tower_modes must be an integer ≥ 1"),
    ({"D1": 2.5}, r"D1 .* must be smaller than D0"),
    ({"lock_rotor": 1, "omega0": 3.0}, r"omega0 must be 0"),
    ({"e": float("nan")}, r"e must be finite"),
    ({"tau": "fast"}, r"tau must be a number"),
    ({"wind": 3.0}, r"unknown parameter 'wind'"),
])
def test_bad_parameters_fail_before_any_simulation(params, match):
    with pytest.raises(mbs.ModelError, match=match):
        wt.build(**params)


def tube_mass(p: dict) -> float:
    """ρ·π·(D0² − D1²)/4·L [kg]: the steel tube alone."""
    return p["rho"] * np.pi * (p["D0"] ** 2 - p["D1"] ** 2) / 4.0 * p["L"]


def test_blades_zero_is_a_rigid_disc():
    """blades=0: the hub alone carries the rotor's m2 and J_C, a thin disc about the shaft
    (world Y, the hub's axis at rotor angle 0), and the structure weighs the tube, m* and m2."""
    p = wt.check_params({"blades": 0})
    cm = wt.compiled(p)
    assert not any(b.startswith("blade") for b in cm.body_names)
    a = cm.arrays
    ih = cm.body_index("hub")
    assert a.mass[ih] == p["m2"]
    np.testing.assert_array_equal(a.com[ih], 0.0)
    np.testing.assert_allclose(a.inertia_o[ih], np.diag([p["J_C"] / 2, p["J_C"], p["J_C"] / 2]),
                               rtol=0.0, atol=1e-12)
    assert a.mass.sum() == pytest.approx(tube_mass(p) + p["m_gondola"] + p["m2"], rel=1e-12)


def test_geometry_at_rest_from_the_compiled_kinematics():
    """At q0, by the engine's kinematics: the tower's top node and the gondola stand at height L
    above the base; the rotor centre is ``overhang`` ahead of them along +Y; the blade roots lie
    at ``hub_radius`` from it at azimuths 0°, 120°, 240° in the rotor plane (ψ = 0 up, towards
    +X), each blade's x axis radial and its z axis (flapwise) along the shaft; the whole model
    weighs the tube, the gondola m* and the rotor m2."""
    p = wt.check_params({})
    cm = wt.compiled(p)
    ws = cm.new_workspace()
    kinematics(cm.arrays, ws, cm.q0, cm.v0)
    base = ws.r[cm.body_index("ground_ry")].copy()
    it = cm.body_index("tower")
    top = ws.r[it] + ws.A[it] @ cm.flexible["tower"].positions[-1]
    np.testing.assert_allclose(top - base, [0.0, 0.0, p["L"]], atol=1e-12)
    np.testing.assert_allclose(ws.r[cm.body_index("gondola")] - base, [0.0, 0.0, p["L"]],
                               atol=1e-12)
    hub = ws.r[cm.body_index("hub")]
    np.testing.assert_allclose(hub - base, [0.0, p["overhang"], p["L"]], atol=1e-12)
    assert p["blades"] == 3
    for k in range(3):
        ib = cm.body_index(f"blade{k + 1}")
        psi = 2.0 * np.pi * k / 3.0
        radial = np.array([np.sin(psi), 0.0, np.cos(psi)])
        np.testing.assert_allclose(ws.r[ib] - hub, p["hub_radius"] * radial, atol=1e-12)
        np.testing.assert_allclose(ws.A[ib][:, 0], radial, atol=1e-12)
        np.testing.assert_allclose(ws.A[ib][:, 2], [0.0, 1.0, 0.0], atol=1e-12)
    total = cm.arrays.mass.sum()
    assert total == pytest.approx(tube_mass(p) + p["m_gondola"] + p["m2"], rel=1e-12)


def test_accelerogram_errors_are_clear(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("0.0 0.1\n0.01 zero\n")
    with pytest.raises(mbs.ModelError, match=r"parameter record: .*bad.txt does not parse.*"
                                             r"line 2"):
        wt.build(record=str(bad))
    at2 = tmp_path / "broken.AT2"
    at2.write_text("PEER\nEVENT\nVELOCITY TIME SERIES\nNPTS= 3, DT= .01 SEC\n0.1 0.2 0.3\n")
    with pytest.raises(mbs.ModelError, match=r"does not parse.*line 3"):
        wt.build(record=str(at2))
    with pytest.raises(mbs.ModelError, match=r"no such file"):
        wt.build(record=str(tmp_path / "missing.AT2"))
    model = wt.build()
    with pytest.raises(mbs.ModelError, match=r"parameter record: give the accelerogram file"):
        wt.prepare(model, "accelerogram", {})
    from mbs.app.cli import main

    assert main(["run", "wind_turbine", "--scenario", "accelerogram", "--set",
                 f"record={bad}", "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()
