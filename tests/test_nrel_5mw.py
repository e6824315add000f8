"""The NREL 5-MW built from its ElastoDyn files against the published frequencies (NREL/TP-500-
38060, Table 9-1), against an independent beam FE of the tower carrying the rotor–nacelle
assembly, and through the command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

import mbs
from mbs.excitation.ground import base_loads
from mbs.flex.fem import beam_fe_from_sections
from mbs.models import nrel_5mw
from mbs.models.nrel_5mw import structure
from mbs.viz.scene import result_animation


@pytest.fixture(scope="module")
def table():
    return nrel_5mw.table_modes()


def test_all_thirteen_rows_of_table_9_1_are_found_and_match(table):
    """Each system frequency within 3 % of the nearer of FAST and ADAMS for at least 12 of the
    13 rows and within 5 % for all (the issue's criterion)."""
    assert table["missing"] == []
    assert [r["label"] for r in table["modes"]] == list(nrel_5mw.TABLE_9_1)
    errors = np.array([abs(r["error"]) for r in table["modes"]])
    assert np.count_nonzero(errors < 0.03) >= 12
    assert errors.max() < 0.05
    for r in table["modes"]:  # the error is against the nearer published value
        fast, adams = nrel_5mw.TABLE_9_1[r["label"]]
        assert abs(r["error"]) == pytest.approx(
            min(abs(r["f_Hz"] / fast - 1), abs(r["f_Hz"] / adams - 1)))


@pytest.mark.parametrize("over", [{"tower_modes": 4},
                                  {"blade_flap_modes": 3},
                                  {"tower_elements": 60, "blade_elements": 60}])
def test_labels_are_stable_under_mode_count_and_mesh_changes(table, over):
    """More modes or a finer mesh find the same 13 labels at frequencies within 1 %. (Fewer do
    not: a 2-mode tower basis puts the 2nd tower modes 6–10 % high, mixed with the collective
    edgewise mode, which is why the default keeps 3; a second edgewise mode per blade brings
    the collective edgewise mode down to 2.75 Hz, where it shares the 2nd side-to-side tower
    mode's energy with the drivetrain, and that row's label changes as the physics does.)"""
    other = nrel_5mw.table_modes(over)
    assert other["missing"] == []
    for a, b in zip(table["modes"], other["modes"]):
        assert a["label"] == b["label"]
        assert b["f_Hz"] == pytest.approx(a["f_Hz"], rel=0.01)


def _fe_tower_with_rigid_top(gravity: float) -> tuple[float, float]:
    """First fore–aft and side-to-side frequencies [Hz] of the tower as converged beam FE with
    the rotor–nacelle assembly as a rigid 6×6 mass block on the top node (offset mass centre
    included) and the axial preload of the weights above each element."""
    main = structure.elastodyn()
    blade = structure.blade_beam(main, 2, 1, 48)
    m, c, J = structure.rna_properties(main, blade)
    fe = beam_fe_from_sections(structure.tower_table(main), 120)
    R = structure.R_TOWER
    cb, Jb = R.T @ c, R.T @ J @ R  # tower body axes
    skew = np.array([[0, -cb[2], cb[1]], [cb[2], 0, -cb[0]], [-cb[1], cb[0], 0]])
    block = np.block([[m * np.eye(3), -m * skew],
                      [m * skew, Jb + m * (cb @ cb * np.eye(3) - np.outer(cb, cb))]])
    M = fe.M_consistent.copy()
    top = slice(6 * (fe.n_nodes - 1), 6 * fe.n_nodes)
    M[top, top] += block
    beyond = (np.arange(fe.n_nodes)[None, :] >= fe.element_nodes[:, 1:2])
    N = -gravity * (beyond @ fe.node_masses + m)
    K = fe.K + fe.geometric_stiffness(N)
    out = []
    for dofs in ((2, 4), (1, 5)):  # fore–aft: body z; side-to-side: body y
        free = [i for i in fe.free_dofs if i % 6 in dofs]
        w2 = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True,
                               subset_by_index=[0, 0])
        out.append(float(np.sqrt(w2[0]) / (2 * np.pi)))
    return out[0], out[1]


@pytest.mark.parametrize("gravity", [0, 1])
def test_tower_with_the_rna_matches_an_independent_fe(gravity):
    res = nrel_5mw.tower_rna({"gravity": gravity})
    fa, ss = _fe_tower_with_rigid_top(9.80665 * gravity)
    assert res["fore_aft_1"] == pytest.approx(fa, rel=3e-3)
    assert res["side_side_1"] == pytest.approx(ss, rel=3e-3)


def test_the_rna_weight_lowers_the_tower_frequencies():
    """P-delta: the 350 t on top lower the first tower frequencies by about 1 %, as the FE."""
    on, off = nrel_5mw.tower_rna({"gravity": 1}), nrel_5mw.tower_rna({"gravity": 0})
    drop = 1 - on["fore_aft_1"] / off["fore_aft_1"]
    fa_on, _ = _fe_tower_with_rigid_top(9.80665)
    fa_off, _ = _fe_tower_with_rigid_top(0.0)
    assert 0.005 < drop < 0.03
    assert drop == pytest.approx(1 - fa_on / fa_off, abs=1e-3)


def test_the_model_carries_the_masses_of_the_files():
    main = structure.elastodyn()
    cm = nrel_5mw.compiled()
    names = cm.body_names
    mass = dict(zip(names, cm.arrays.mass))
    assert mass["tower"] == pytest.approx(main.tower.mass(main.tower_length), rel=2e-3)
    assert mass["nacelle"] == main.nacelle_mass
    assert mass["hub"] == main.hub_mass
    for k in (1, 2, 3):
        assert mass[f"blade{k}"] == pytest.approx(main.blades[0].mass(main.blade_length),
                                                  rel=2e-3)
    assert cm.arrays.armature[cm.v_index("generator")] == pytest.approx(
        main.generator_inertia * main.gearbox_ratio ** 2)


def test_campbell_whirls_split_by_twice_the_rotor_speed():
    """In the fixed frame the asymmetric edgewise pair are the rotating mode ∓ Ω: at 15 rpm
    they lie 2·0.25 Hz apart; the collective flap stiffens with the speed."""
    c = nrel_5mw.campbell(rpm=[0.0, 7.5, 15.0])
    fw = c["modes"]["1st blade asymmetric edgewise FW"]
    bw = c["modes"]["1st blade asymmetric edgewise BW"]
    assert fw[2] - bw[2] == pytest.approx(2 * 15.0 / 60.0, abs=0.02)
    flap = c["modes"]["1st blade collective flap"]
    assert flap[0] < flap[1] < flap[2]
    tower = c["modes"]["1st tower side-to-side"]
    assert max(tower) - min(tower) < 0.01 * tower[0]


def _mbs(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=900)


def test_cli_analytic_json_has_the_table_the_tower_and_the_blade():
    out = _mbs("analytic", "nrel_5mw", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert [m["label"] for m in res["modes"]] == list(nrel_5mw.TABLE_9_1)
    assert set(res["tower_rna"]) >= {"fore_aft_1", "side_side_1"}
    assert set(res["blade"]) >= {"flap_1", "flap_2", "edge_1"}
    assert 0.6 < res["blade"]["flap_1"] < 0.75 < res["blade"]["edge_1"] < res["blade"]["flap_2"]


def test_cli_earthquake_writes_base_loads_plots_and_a_deformed_viewer(tmp_path):
    out = _mbs("run", "nrel_5mw", "--scenario", "earthquake", "--t-end", "2",
               "--out", str(tmp_path / "run"))
    assert out.returncode == 0, out.stderr
    run = tmp_path / "run"
    summary = json.loads((run / "summary.json").read_text())
    assert summary["status"] == 0
    assert {"peak_base_shear", "peak_overturning_moment"} <= set(summary)
    assert (run / "nrel_5mw_histories.png").stat().st_size > 10_000
    assert (run / "viewer.html").stat().st_size > 10_000
    r = mbs.Result.load(run / "result.npz")
    cm = nrel_5mw.compiled(r.meta["params"], "earthquake")
    # the viewer draws tower and blades deformed: a segment between each pair of nodes, whose
    # tip segment moves relative to the body frame as the modes deflect
    anim = result_animation(cm, r)
    tip = [k for k in anim.poses if "tower/seg" in k][-1]
    assert len([k for k in anim.poses if "blade1/seg" in k]) > 10
    top = anim.poses[tip][:, :3, 3]
    assert np.ptp(top[:, 1]) > 0.05  # the tower top sways side to side by decimetres
    # the reactions of the base coordinates are the Newton–Euler base loads of the motion
    loads = base_loads(cm, r)
    shear_y = r.reaction("ground.y")
    assert np.abs(shear_y - loads["shear"][:, 1]).max() < 1e-6 * np.abs(shear_y).max()
    assert np.abs(shear_y).max() > 1e6  # the quake really loads the base (MN)


def test_benchmark_runs_and_meets_its_accuracy():
    root = str(Path(__file__).resolve().parents[1])
    if root not in sys.path:
        sys.path.insert(0, root)
    from benchmarks import bench_nrel_5mw

    out = bench_nrel_5mw.run(quick=True)
    assert {r["integrator"] for r in out["rows"]} == {"mbs dopri5 (numba)",
                                                      "mbs dop853 (numba)"}
    for r in out["rows"]:
        assert max(r["tower-top error"], r["blade-tip error"]) < bench_nrel_5mw.TOL


def test_free_decay_follows_the_linearized_model():
    """A small decay (tower top 5 cm fore–aft from the static equilibrium): the nonlinear run
    of the engine against the state-matrix exponential of its linearization there,
    x(t) = exp(A·t)·x0, a second formulation of the same motion; and the decay's damping ratio
    (logarithmic decrement of the top) as the same decrement of the linear solution."""
    from mbs.analysis.equilibrium import linearize_at_equilibrium
    from mbs.app.runner import run_scenario
    from mbs.models.nrel_5mw.outputs import _log_decrement_damping

    cm, r, figures = run_scenario(nrel_5mw, "decay", {"decay_top": 0.05}, t_end=20.0)
    assert r.success
    lin = linearize_at_equilibrium(cm)
    free = [cm.q_index(n) for n in lin.coord_names]
    q_eq = lin.q[free]
    x0 = np.concatenate([r.q[0, free] - q_eq, r.qd[0, free]])
    tower = cm.flexible["tower"]
    top = (structure.R_TOWER @ tower.phi[-1])[0]
    rows = [lin.coord_names.index(f"tower.{m}") for m in tower.mode_names]
    step = scipy.linalg.expm(lin.A * (r.t[1] - r.t[0]))
    x = np.empty((r.t.size, x0.size))
    x[0] = x0
    for k in range(1, r.t.size):
        x[k] = step @ x[k - 1]
    linear_top = x[:, rows] @ top + r.sensors["tower_top"][0, 0] - x0[rows] @ top
    engine_top = r.sensors["tower_top"][:, 0]
    assert np.abs(engine_top - linear_top).max() < 0.02 * 0.05
    zeta_lin = _log_decrement_damping(r.t, linear_top)
    assert figures["decay_damping_ratio"] == pytest.approx(zeta_lin, rel=0.02)
    assert figures["max_tower_top_fore_aft"] == pytest.approx(
        np.abs(engine_top).max(), rel=1e-12)


def test_run_up_follows_the_two_inertia_drivetrain():
    """Free rotor from rest under M0·(1 − Ω_g/Ω_r) on the generator: the engine's hub speed
    against the two-inertia torsion model J_g·θ̈_g = M − k·d − c·ḋ, J_h·θ̈_h = k·d + c·ḋ
    (d = θ_g − θ_h; J_h the rotor's polar inertia: hub and the lumped blades about the shaft),
    integrated by scipy. The blades' edgewise bending lets the light hub lead the blade tips
    in the first second (by up to 2.4 % of the rated speed); from 5 s on the two agree."""
    from mbs.app.runner import run_scenario

    _, r, _ = run_scenario(nrel_5mw, "runup", {}, t_end=20.0)
    assert r.success
    p = nrel_5mw.check_params({})
    main = structure.elastodyn()
    blade = structure.blade_beam(main, 2, 1, 48)
    J_g = main.generator_inertia * main.gearbox_ratio ** 2
    J_h = main.hub_inertia
    mb, cb, Jb = structure.lumped_mass_properties(blade.masses, blade.positions, blade.inertias)
    for root in structure.geometry(main).blade_root_frames(0.0, frame="shaft"):
        R, c = root.rotation, root.position + root.rotation @ cb
        J_h += (R @ Jb @ R.T + mb * (c @ c * np.eye(3) - np.outer(c, c)))[0, 0]
    k, c_d = main.drivetrain_stiffness, main.drivetrain_damping
    m0, w_r = p["drive_torque"], p["rated_speed"]

    def rhs(t, y):
        d, dd, wg = y[0] - y[1], y[2] - y[3], y[2]
        torque = m0 * (1 - wg / w_r)
        return [y[2], y[3], (torque - k * d - c_d * dd) / J_g, (k * d + c_d * dd) / J_h]

    ref = scipy.integrate.solve_ivp(rhs, (0, r.t[-1]), [0, 0, 0, 0], t_eval=r.t, rtol=1e-10,
                                    atol=1e-12)
    omega = r.coord("generator", 1) + r.coord("drivetrain", 1)
    late = r.t >= 5.0  # the first seconds ring: the hub leads its blades by their edge bending
    assert np.abs(omega - ref.y[3])[late].max() < 0.005 * w_r
    assert np.abs(omega - ref.y[3]).max() < 0.03 * w_r
    assert omega[-1] > 0.6 * w_r
