"""From model and result to the browser: generated geometry, poses, magnification, traces,
mesh bodies, the exported page in a real browser, and ``mbs view``.

References are independent of the code under test: closed-form poses of a planar double
pendulum on a carriage, closed-form mass properties of boxes and polygonal prisms, the exact
period of a compound pendulum (complete elliptic integral), and the coordinates of the rotor on
the column. Browser tests use the system Chromium through playwright and are skipped, with the
reason, when either is missing. Set ``MBS_SCENE_SCREENSHOT=path.png`` to keep the screenshot of
the rotor on its column (``docs/img/rotor_column_viewer.png`` was made so).
"""

from __future__ import annotations

import argparse
import base64
import math
import os
import re
import shutil
import subprocess
import sys
import urllib.request
from io import BytesIO
from pathlib import Path

import numpy as np
import pytest
import umsgpack
from conftest import launched, reap, stop_live_server
from scipy.special import ellipk

import mbs
from mbs.app.cli import UsageError
from mbs.app.view import view_command
from mbs.base.codes import PRISMATIC
from mbs.core.kernels import kinematics
from mbs.models import rotor_column
from mbs.viz import geometry as g
from mbs.viz import objects as vo
from mbs.viz import scene
from mbs.viz.viewer import keyframe_indices

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("MBS_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                 "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def embedded_commands(page: str) -> list[dict]:
    block = re.search(r"var commands = \[(.*?)\];", page, re.DOTALL)
    assert block is not None, "no embedded command list"
    return [umsgpack.unpackb(base64.b64decode(s)) for s in re.findall(r'"([^"]+)"', block[1])]


# ---------------------------------------------------------------------------------------------
# Generated geometry
# ---------------------------------------------------------------------------------------------


def shapes_model() -> mbs.Model:
    rng = np.random.default_rng(7)
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    R = q * np.sign(np.diag(r))
    if np.linalg.det(R) < 0:
        R[:, 0] = -R[:, 0]
    m = mbs.Model("shapes")
    # A general body: the central inertia of a 0.6 × 0.3 × 0.1 m box of 5 kg, turned by R.
    a, b, c = 0.6, 0.3, 0.1
    J_box = 5.0 / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    m.add_body("brick", mass=5.0, com=(0.1, -0.2, 0.3), inertia=R @ J_box @ R.T,
               joint=mbs.Revolute(axis=(0, 0, 1)))
    # A thin disc about x: polar 2·J_d.
    m.add_body("wheel", mass=2.0, inertia=(0.04, 0.02, 0.02), parent="brick", at=(1, 0, 0),
               joint=mbs.Revolute(axis=(1, 0, 0)))
    # A slender rod along z (no axial moment).
    m.add_body("rod", mass=3.0, com=(0, 0, -0.5), inertia=(0.25, 0.25, 0.0), parent="brick",
               at=(0, 1, 0), joint=mbs.Revolute(axis=(0, 1, 0)))
    m.add_body("frame", mass=0.0, parent="brick", at=(0, -1, 0),
               joint=mbs.Prismatic(axis=(1, 0, 0)))
    m.add_body("bead", mass=0.5, parent="frame")
    m.add_body("base", mass=10.0, inertia=(1.0, 1.0, 1.0), at=(0, 0, -1))  # welded to the world
    return m


def test_generated_shapes_have_the_bodies_mass_properties() -> None:
    model = shapes_model()
    cm = model.compile()
    objs = {o.name: o for o in scene.scene_objects(cm)}
    assert "body/frame/shape" not in objs  # massless frames get nothing
    for name in ("brick", "wheel", "rod", "bead", "base"):
        assert f"body/{name}/shape" in objs
    bodies = model.bodies
    # Box: the uniform solid of the generated mesh has the body's mass centre and inertia.
    brick = objs["body/brick/shape"]
    assert brick.opacity == pytest.approx(vo.GENERATED_OPACITY)
    mass, com, J = g.mass_properties(brick.mesh, 5.0 / brick.mesh.volume)
    np.testing.assert_allclose(com, bodies["brick"].com, atol=1e-12)
    np.testing.assert_allclose(J, bodies["brick"].inertia, atol=1e-12)
    # Thin disc about x: radius from the polar moment, J_x = m r²/2; thin along x.
    wheel = objs["body/wheel/shape"].mesh
    ext = wheel.extents
    r = math.sqrt(2 * 0.04 / 2.0)
    np.testing.assert_allclose(ext[1:], 2 * r, rtol=1e-9)
    assert ext[0] == pytest.approx(vo._MIN_DISC_THICKNESS * r)
    # Its index mark: some faces darker than the body colour.
    colors = np.unique(wheel.visual.face_colors[:, :3], axis=0)
    assert len(colors) == 2
    # Rod along z: length from J_d = m h²/12; thin radius; centred on the mass centre.
    rod = objs["body/rod/shape"].mesh
    h = math.sqrt(12 * 0.25 / 3.0)
    assert rod.extents[2] == pytest.approx(h, rel=1e-9)
    assert rod.extents[0] == pytest.approx(vo._MIN_ASPECT * h, rel=1e-3)
    np.testing.assert_allclose(rod.bounds.mean(axis=0), [0, 0, -0.5], atol=1e-12)
    # Point mass: a sphere of radius 5 % of the model size.
    bead = objs["body/bead/shape"].mesh
    L = scene._build_scene_size(cm)
    assert bead.bounding_sphere.primitive.radius == pytest.approx(0.05 * L, rel=1e-6)
    # The welded base never moves: drawn in world coordinates (a cube of J = m a²/6 at z = -1).
    base = objs["body/base/shape"].mesh
    np.testing.assert_allclose(base.extents, math.sqrt(6 * 1.0 / 10.0), rtol=1e-9)
    np.testing.assert_allclose(base.bounds.mean(axis=0), [0, 0, -1], atol=1e-12)
    # Distinct palette colours per drawn body; ground and axes present.
    drawn = [objs[f"body/{n}/shape"].color for n in ("brick", "wheel", "rod", "bead", "base")]
    assert len(set(drawn)) == 5
    assert {"ground", "axes"} <= set(objs)


def test_user_visuals_replace_generated_geometry(tmp_path) -> None:
    m = shapes_model()
    plate = g.box([0.2, 0.1, 0.05])
    m.add_visual("brick", plate, color=(1.0, 0.0, 0.0), opacity=0.5, origin=translation([0, 0, 2]))
    stl = tmp_path / "can.stl"
    g.cylinder(0.1, 0.3).export(stl)
    m.add_visual("frame", str(stl))  # a massless frame with a user visual is drawn
    m.add_visual("rod", None, color=(0.0, 0.0, 1.0))  # the generated shape, in the user colour
    cm = m.compile()
    objs = {o.name: o for o in scene.scene_objects(cm)}
    assert "body/brick/shape" not in objs
    v = objs["body/brick/visual"]
    assert v.color == (1.0, 0.0, 0.0) and v.opacity == 0.5
    np.testing.assert_allclose(v.mesh.bounds.mean(axis=0), [0, 0, 2], atol=1e-12)
    np.testing.assert_allclose(objs["body/frame/visual"].mesh.extents, [0.2, 0.2, 0.3], atol=1e-9)
    assert objs["body/rod/shape"].color == (0.0, 0.0, 1.0)
    assert plate.bounds.mean(axis=0) == pytest.approx([0, 0, 0])  # the user's mesh is untouched
    bad = shapes_model()
    bad.add_visual("brick", g.box([1, 1, 1]), origin=np.eye(3))
    with pytest.raises(mbs.ModelError, match="brick.*4×4"):
        scene.scene_objects(bad.compile())


# ---------------------------------------------------------------------------------------------
# Poses against closed forms
# ---------------------------------------------------------------------------------------------

L1, L2 = 0.8, 0.5  # [m]


def pendulum_model() -> mbs.Model:
    """A double pendulum in the x-z plane on a carriage along x, a spring from a world point to
    the lower bob; closed-form poses below."""
    m = mbs.Model("carriage pendulum", gravity=(0, 0, -9.81))
    m.add_body("cart", mass=2.0, inertia=(0.1, 0.2, 0.2), joint=mbs.Prismatic(axis=(1, 0, 0),
               names=("x",)))
    m.add_coordinate_spring("cart_spring", "x", stiffness=50.0)
    m.add_body("upper", mass=1.0, com=(0, 0, -L1 / 2), inertia=(0.05, 0.05, 0.001),
               parent="cart", joint=mbs.Revolute(axis=(0, 1, 0), q0=0.6, names=("th1",)))
    m.add_body("lower", mass=0.7, com=(0, 0, -L2), parent="upper", at=(0, 0, -L1),
               joint=mbs.Revolute(axis=(0, 1, 0), q0=-0.3, names=("th2",)))
    m.add_point("anchor", "world", (1.0, 0.0, -1.0))
    m.add_point("bob", "lower", (0.0, 0.0, -L2))
    m.add_spring_damper("tie", "anchor", "bob", stiffness=20.0)
    return m


def pendulum_poses(x: float, th1: float, th2: float) -> dict[str, np.ndarray]:
    T_cart = translation([x, 0, 0])
    T_up = T_cart.copy()
    T_up[:3, :3] = rot_y(th1)
    T_low = T_up @ translation([0, 0, -L1])
    T_low[:3, :3] = rot_y(th1 + th2)
    return {"cart": T_cart, "upper": T_up, "lower": T_low}


@pytest.fixture(scope="module")
def pendulum_run():
    cm = pendulum_model().compile()
    return cm, mbs.simulate(cm, 1.0, dt_out=0.01, progress=False)


def test_poses_follow_the_closed_form_kinematics(pendulum_run) -> None:
    cm, r = pendulum_run
    anim = scene.result_animation(cm, r, max_frames=25)
    assert anim.n_frames == 25
    frames = np.round(np.linspace(0, r.t.size - 1, 25)).astype(int)
    np.testing.assert_allclose(anim.times, r.t[frames])
    n_coils = scene.SPRING_COILS
    # the three bodies' shapes, the bob marker and the coils move; the anchor marker is static
    assert set(anim.poses) == {"body/cart/shape", "body/upper/shape", "body/lower/shape",
                               "point/bob", *(f"spring/tie/coil{c:02d}" for c in range(n_coils))}
    for f, k in enumerate(frames):
        exact = pendulum_poses(*r.q[k])
        for body in ("cart", "upper", "lower"):
            np.testing.assert_allclose(anim.poses[f"body/{body}/shape"][f], exact[body],
                                       atol=1e-12)
        bob = exact["lower"] @ np.array([0, 0, -L2, 1.0])
        np.testing.assert_allclose(anim.poses["point/bob"][f][:3, 3], bob[:3], atol=1e-12)
        anchor = np.array([1.0, 0.0, -1.0])
        for c in range(n_coils):
            T = anim.poses[f"spring/tie/coil{c:02d}"][f]
            np.testing.assert_allclose(T[:3, 3], anchor + (c + 0.5) / n_coils * (bob[:3] - anchor),
                                       atol=1e-12)
            u = (bob[:3] - anchor) / np.linalg.norm(bob[:3] - anchor)
            np.testing.assert_allclose(T[:3, 2], u, atol=1e-12)  # ring normal on the line
    objs = {o.name: o for o in scene.scene_objects(cm)}
    np.testing.assert_allclose(objs["point/anchor"].mesh.bounds.mean(axis=0), anchor, atol=1e-12)


def test_scale_magnifies_translations_only(pendulum_run) -> None:
    cm, r = pendulum_run
    anim = scene.result_animation(cm, r, scale=10.0, max_frames=5)
    frames = np.round(np.linspace(0, r.t.size - 1, 5)).astype(int)
    for f, k in enumerate(frames):
        x, th1, th2 = r.q[k]
        exact = pendulum_poses(10.0 * x, th1, th2)  # q0 of x is 0; angles unscaled
        np.testing.assert_allclose(anim.poses["body/lower/shape"][f], exact["lower"], atol=1e-12)
    with pytest.raises(ValueError, match="'th1' is not translational"):
        scene.result_animation(cm, r, scale={"th1": 3.0})
    with pytest.raises(ValueError, match="'nope' is not a coordinate.*Valid names: \\['x'\\]"):
        scene.result_animation(cm, r, scale={"nope": 3.0})
    with pytest.raises(ValueError, match="scale must be finite and > 0"):
        scene.result_animation(cm, r, scale=0.0)


@pytest.fixture(scope="module")
def rotor_run():
    """The rotor on the column (the paper's model, defaults) for 5 s: it passes resonance."""
    model = rotor_column.build()
    model.visuals.clear()  # the generated geometry only: the checks below count its objects
    cm = model.compile()
    r = mbs.simulate(cm, 5.0, dt_out=0.005, progress=False)
    r.meta.update({"scenario": "runup"})
    return cm, r


def test_rotor_orbit_magnified_and_traced(rotor_run) -> None:
    cm, r = rotor_run
    s = 50.0
    anim = scene.result_animation(cm, r, scale=s, max_frames=40,
                                  traces={"rotor": "world", "stator": "world"})
    frames = np.round(np.linspace(0, r.t.size - 1, 40)).astype(int)
    q1, q2, q3, q4 = (r.coord(n)[frames] for n in ("q1", "q2", "q3", "q4"))
    T = anim.poses["body/rotor/shape"]
    np.testing.assert_allclose(T[:, 0, 3], s * q2, atol=1e-12)
    np.testing.assert_allclose(T[:, 1, 3], s * q3, atol=1e-12)
    for f in range(40):
        np.testing.assert_allclose(T[f, :3, :3], rot_z(q4[f]), atol=1e-9)  # true spin
    np.testing.assert_allclose(anim.poses["body/stator/shape"][:, 0, 3], s * q1, atol=1e-12)
    # Traces use every sample; the rotor's relative to the stator is s·(q2 − q1, q3).
    np.testing.assert_allclose(anim.traces["rotor/world"][:, :2],
                               s * np.column_stack([r.coord("q2"), r.coord("q3")]), atol=1e-12)
    rel = scene.result_animation(cm, r, scale=s, max_frames=2, traces={"rotor": "stator"})
    np.testing.assert_allclose(
        rel.traces["rotor/stator"][:, :2],
        s * np.column_stack([r.coord("q2") - r.coord("q1"), r.coord("q3")]), atol=1e-12)
    # The auto scale: 1-2-5 magnification drawing the largest excursion at ≤ 20 % of L.
    L = scene._build_scene_size(cm)
    excursion = np.abs(r.q[:, :3]).max()
    a = scene.auto_scale(cm, r)
    assert a * excursion <= 0.2 * L < 2.5 * a * excursion
    with pytest.raises(ValueError, match="traces\\['rotor'\\].*Valid bodies"):
        scene.result_animation(cm, r, traces={"rotor": "nowhere"})


def test_prescribed_ground_motion_is_not_scaled() -> None:
    model = rotor_column.build(quake_start=0.0)
    model.visuals.clear()
    rotor_column.prepare(model, "earthquake", model.params)
    cm = model.compile()
    r = mbs.simulate(cm, 1.0, dt_out=0.01, progress=False)
    anim = scene.result_animation(cm, r, scale=20.0, max_frames=10)
    frames = np.round(np.linspace(0, r.t.size - 1, 10)).astype(int)
    xg, q1 = r.coord("ground.x")[frames], r.coord("q1")[frames]
    assert np.abs(xg).max() > 0.01
    np.testing.assert_allclose(anim.poses["body/stator/shape"][:, 0, 3], xg + 20.0 * q1,
                               atol=1e-12)
    both = scene.result_animation(cm, r, scale={"ground.x": 2.0, "q1": 20.0}, max_frames=10)
    np.testing.assert_allclose(both.poses["body/stator/shape"][:, 0, 3], 2.0 * xg + 20.0 * q1,
                               atol=1e-12)


def test_result_must_match_the_model(rotor_run, pendulum_run) -> None:
    with pytest.raises(ValueError, match="coordinates .* are not those of model"):
        scene.result_animation(pendulum_run[0], rotor_run[1])


def test_export_of_a_20_s_run_at_200_hz_keeps_the_playback_keyframes(tmp_path) -> None:
    """The page of a long, finely sampled run holds only the keyframes playback shows (its
    export time is measured by ``python -m benchmarks.bench_viewer``)."""
    model = rotor_column.build()
    model.visuals.clear()
    cm = model.compile()
    r = mbs.simulate(cm, 20.0, dt_out=0.005, progress=False)
    assert r.t.size == 4001
    path = scene.export_result_html(cm, r, tmp_path / "viewer.html")
    page = path.read_text()
    (cmd,) = [c for c in embedded_commands(page) if c["type"] == "set_animation"]
    # the generated shapes of the two bodies with mass, the 2 shaft points, the coils
    assert [a["path"].removeprefix("/meshcat/bodies/") for a in cmd["animations"]] == [
        "body/stator/shape", "body/rotor/shape", "point/shaft_stator", "point/shaft_rotor",
        *(f"spring/shaft/coil{k:02d}" for k in range(scene.SPRING_COILS))]
    keys = keyframe_indices(r.t, speed=1.0, max_fps=30.0)
    track = cmd["animations"][0]["clip"]["tracks"][0]
    assert len(track["keys"]) == keys.indices.size == 572  # every 7th of 4001 samples
    assert f"rotor_column — displacements ×{scene.auto_scale(cm, r):g}" in page


# ---------------------------------------------------------------------------------------------
# Bodies from meshes
# ---------------------------------------------------------------------------------------------


def test_mesh_bodies_get_closed_form_mass_and_inertia() -> None:
    rho = 7850.0
    m = mbs.Model("meshes")
    a, b, c = 0.3, 0.2, 0.1
    brick = g.box([a, b, c])
    brick.apply_translation([0.5, 0.0, 0.25])
    body = scene.add_mesh_body(m, "brick", brick, rho, joint=mbs.Revolute(axis=(0, 0, 1)))
    mass = rho * a * b * c
    assert body.mass == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(body.com, [0.5, 0.0, 0.25], atol=1e-12)
    np.testing.assert_allclose(
        body.inertia, mass / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b]),
        rtol=1e-12, atol=1e-15)
    # A cylinder is a regular n-gon prism: area n R² sin(θ)/2 and polar second moment of area
    # n R⁴ sin(θ)(2 + cos θ)/12 with θ = 2π/n (isotropic in the plane), circumradius R.
    R, h, n = 0.1, 0.4, 48
    scene.add_mesh_body(m, "can", g.cylinder(R, h, sections=n), rho, parent="brick")
    can = m.bodies["can"]
    th = 2 * math.pi / n
    area = n * R * R * math.sin(th) / 2
    polar = n * R**4 * math.sin(th) * (2 + math.cos(th)) / 12
    mc = rho * area * h
    assert can.mass == pytest.approx(mc, rel=1e-12)
    np.testing.assert_allclose(
        can.inertia, np.diag([rho * h * polar / 2 + mc * h * h / 12] * 2 + [rho * h * polar]),
        rtol=1e-10, atol=1e-15)
    assert can.mass == pytest.approx(rho * math.pi * R * R * h, rel=3e-3)  # near the circle
    assert len(m.visuals["can"]) == 1 and m.visuals["can"][0]["mesh"] is not None
    cm = m.compile()
    assert {o.name for o in scene.scene_objects(cm)} >= {"body/brick/visual", "body/can/visual"}
    open_box = g.box([1, 1, 1])
    open_box.update_faces(np.arange(len(open_box.faces)) > 0)
    with pytest.raises(mbs.ModelError, match="body 'lid'.*not watertight"):
        scene.add_mesh_body(m, "lid", open_box, rho)
    with pytest.raises(TypeError, match="mass come from the mesh"):
        scene.add_mesh_body(m, "heavy", g.box([1, 1, 1]), rho, mass=3.0)


def test_mesh_pendulum_has_the_compound_pendulum_period(tmp_path) -> None:
    """A steel bar 0.04 × 0.04 × 0.8 m from an STL file, hinged at its top end about y: the
    exact period of the compound pendulum at amplitude θ0 is 4·√(I_O/(m g d))·K(sin²(θ0/2))."""
    bar = g.box([0.04, 0.04, 0.8])
    bar.apply_translation([0.0, 0.0, -0.4])
    stl = tmp_path / "bar.stl"
    bar.export(stl)
    theta0, grav = 0.5, 9.81
    m = mbs.Model("bar pendulum", gravity=(0, 0, -grav))
    body = scene.add_mesh_body(m, "bar", stl, 7850.0,
                               joint=mbs.Revolute(axis=(0, 1, 0), q0=theta0))
    mass, d = 7850.0 * 0.04 * 0.04 * 0.8, 0.4
    I_O = mass * (0.04**2 + 0.8**2) / 12 + mass * d * d
    assert body.mass == pytest.approx(mass, rel=1e-6)  # STL stores float32 vertices
    period = 4 * math.sqrt(I_O / (mass * grav * d)) * ellipk(math.sin(theta0 / 2) ** 2)
    r = mbs.simulate(m, 3.2 * period, dt_out=1e-3, rtol=1e-11, atol=1e-12, progress=False)
    th = r.coord("bar.angle")
    k = np.nonzero((th[:-1] > 0) & (th[1:] <= 0))[0]
    crossings = r.t[k] + th[k] / (th[k] - th[k + 1]) * (r.t[k + 1] - r.t[k])
    assert crossings.size >= 3
    measured = np.diff(crossings).mean()
    assert measured == pytest.approx(period, rel=1e-6)


# ---------------------------------------------------------------------------------------------
# The page in a real browser
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium, or set MBS_CHROMIUM)")
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="playwright is not installed (pip install playwright)")
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


def open_page(browser, path: Path, size=(960, 600)):
    """Open ``path``; returns the page and lists of page errors, console errors and requests
    (any request but the file itself is aborted)."""
    page = browser.new_page(viewport={"width": size[0], "height": size[1]})
    url = path.as_uri()
    errors, console, requests = [], [], []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda msg: console.append(msg.text) if msg.type == "error" else None)

    def route(r):
        requests.append(r.request.url)
        r.continue_() if r.request.url == url else r.abort()

    page.route("**/*", route)
    page.goto(url)
    page.wait_for_function("() => window.viewer && viewer.animator.actions.length > 0")
    return page, errors, console, requests


def settle(page) -> None:
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def pixels(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(BytesIO(page.screenshot())).convert("RGB"), dtype=float)


def test_rotor_page_in_browser(browser, rotor_run, tmp_path) -> None:
    cm, r = rotor_run
    path = scene.export_result_html(cm, r, tmp_path / "viewer.html", scale=50)
    page, errors, console, requests = open_page(browser, path)
    info = page.evaluate("""() => ({
        n: viewer.animator.actions.length,
        keys: viewer.animator.actions.map(a => a.getClip().tracks[0].times.length),
        duration: viewer.animator.duration,
        names: viewer.animator.actions.map(a => a.getRoot().name)})""")
    # Animated: the stator's sphere, the rotor's disc, the two shaft points and the coils.
    assert info["n"] == 2 + 2 + scene.SPRING_COILS
    n_keys = keyframe_indices(r.t, speed=1.0, max_fps=30.0).indices.size
    assert info["keys"] == [n_keys] * info["n"]
    assert info["duration"] == pytest.approx(r.t[-1], rel=1e-6)
    page.evaluate("() => { viewer.animator.pause(); viewer.animator.seek(4.6); }")
    settle(page)
    shot = pixels(page)
    assert shot.std(axis=(0, 1)).mean() > 10.0
    # Hiding the bodies changes the picture: the model is on the canvas, not only the ground.
    page.evaluate("() => { viewer.scene_tree.find(['meshcat', 'bodies', 'body']).object.visible"
                  " = false; viewer.set_dirty(); }")
    settle(page)
    changed = np.abs(shot - pixels(page)).max(axis=2) > 30.0
    assert changed.mean() > 0.005, f"only {changed.mean():.2%} of pixels show the bodies"
    assert errors == [] and console == []
    assert requests == [path.as_uri()], f"network requests: {requests}"
    page.close()


def rotor_on_column_visuals(model: mbs.Model) -> None:
    """A stator block and column under the rotor, and a hub: geometry for the picture only."""
    model.add_visual("stator", g.box([0.5, 0.5, 0.3]), color=(0.55, 0.57, 0.62),
                     origin=translation([0, 0, -0.2]))
    model.add_visual("stator", g.tube(0.3, 0.22, 1.4), color=(0.82, 0.82, 0.84),
                     origin=translation([0, 0, -1.05]))
    model.add_visual("rotor", None)  # keep the generated disc
    model.add_visual("rotor", g.cylinder(0.04, 0.12), color=(0.25, 0.25, 0.27),
                     origin=translation([0, 0, -0.06]))


def test_rotor_on_column_screenshot(browser, tmp_path) -> None:
    model = rotor_column.build()
    model.visuals.clear()
    rotor_on_column_visuals(model)
    cm = model.compile()
    r = mbs.simulate(cm, 8.0, dt_out=0.005, progress=False)
    path = scene.export_result_html(cm, r, tmp_path / "column.html", scale=50)
    page, errors, console, requests = open_page(browser, path, size=(1200, 800))
    # At the largest shaft deflection, seen from above and aside, the whole model in view.
    rel = np.hypot(r.coord("q2") - r.coord("q1"), r.coord("q3"))
    t_peak = float(r.t[rel.argmax()])
    page.evaluate(f"() => {{ viewer.animator.pause(); viewer.animator.seek({t_peak}); }}")
    # meshcat's orbit controls look at `controls.target` in world axes (three.js: y up).
    page.evaluate("""([p, c]) => {
        viewer.handle_command({type: 'set_transform', path: '/Cameras/default',
            matrix: new Float32Array([1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1])});
        viewer.controls.target.set(p[0], p[2], -p[1]);
        viewer.set_property(['Cameras', 'default', 'rotated', '<object>'], 'position',
                            [p[0] + c[0], p[2] + c[2], -(p[1] + c[1])]);
        viewer.controls.update(); viewer.set_dirty(); }""", [[0.0, 0.0, -0.6], [0.8, -1.2, 1.0]])
    settle(page)
    shot = page.screenshot()
    if os.environ.get("MBS_SCENE_SCREENSHOT"):
        Path(os.environ["MBS_SCENE_SCREENSHOT"]).write_bytes(shot)
    assert pixels(page).std(axis=(0, 1)).mean() > 10.0
    assert errors == [] and console == [] and requests == [path.as_uri()]
    page.close()


# ---------------------------------------------------------------------------------------------
# mbs run / mbs view
# ---------------------------------------------------------------------------------------------


def mbs_cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300, **kw)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run") / "runup"
    p = mbs_cli("run", "rotor_column", "--t-end", "3", "--out", str(out), "--no-plots",
                "--no-progress")
    assert p.returncode == 0, p.stderr
    assert (out / "viewer.html").is_file()  # mbs run writes the page
    return out


def test_view_html_writes_the_page(run_dir, tmp_path) -> None:
    out = tmp_path / "page.html"
    p = mbs_cli("view", str(run_dir), "--html", str(out), "--scale", "20", "--speed", "0.5")
    assert p.returncode == 0, p.stderr
    page = out.read_text()
    assert "<title>rotor_column — runup — displacements ×20 — " in page
    (cmd,) = [c for c in embedded_commands(page) if c["type"] == "set_animation"]
    tracks = {a["path"].removeprefix("/meshcat/bodies/"): a["clip"]["tracks"]
              for a in cmd["animations"]}
    # rotor_column's own visuals: stator block and column stub, the rotor's generated disc and
    # its hub (the massless frames rotor_x, rotor_y have none); the 2 shaft points; the coils
    assert list(tracks) == [
        "body/stator/visual0", "body/stator/visual1", "body/rotor/shape0", "body/rotor/visual1",
        "point/shaft_stator", "point/shaft_rotor",
        *(f"spring/shaft/coil{k:02d}" for k in range(scene.SPRING_COILS))]
    r = mbs.Result.load(run_dir / "result.npz")
    keys = keyframe_indices(r.t, speed=0.5, max_fps=30.0).indices
    assert len(tracks["body/stator/visual0"][0]["keys"]) == keys.size
    # Positions: the engine's kinematics at the keyframes, translations magnified 20 times.
    cm = rotor_column.build().compile()
    a = cm.arrays
    factors = np.ones(a.nq)
    factors[[a.qadr[b] for b in range(a.nb) if a.jtype[b] == PRISMATIC]] = 20.0
    ws = cm.new_workspace()
    expected = {name: [] for name in tracks if not name.startswith("spring/")}
    for k in keys:
        kinematics(a, ws, cm.q0 + factors * (r.q[k] - cm.q0), r.qd[k])
        for name in expected:
            kind, owner = name.split("/")[:2]
            if kind == "body":
                expected[name].append(ws.r[cm.body_index(owner)].copy())
            else:
                p = cm.point_names.index(owner)
                b = a.pt_body[p]
                expected[name].append(ws.r[b] + ws.A[b] @ a.pt_pos[p])
    for name, want in expected.items():
        (position,) = [t for t in tracks[name] if t["name"] == ".position"]
        got = np.array([key["value"] for key in position["keys"]])
        np.testing.assert_allclose(got, np.array(want), atol=1e-6, err_msg=name)


@pytest.mark.parametrize("inherited", ["default", "ignored"])
def test_view_serves_live_and_stops_on_ctrl_c(run_dir, inherited) -> None:
    """Ctrl-C stops ``mbs view`` also when it was started with SIGINT ignored."""
    cmd = launched([sys.executable, "-u", "-m", "mbs", "view", str(run_dir / "result.npz")],
                   inherited)
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        lines, match = [], None
        while match is None:
            line = proc.stdout.readline()
            if not line:  # the process ended before printing a URL
                proc.wait(timeout=20)
                pytest.fail(f"mbs view exited ({proc.returncode}) with no URL; stdout "
                            f"{lines!r}, stderr {proc.stderr.read()[-2000:]!r}")
            lines.append(line)
            match = re.search(r"(http://127\.0\.0\.1:(\d+)/static/)", line)
        with urllib.request.urlopen(match[1], timeout=10) as resp:
            assert resp.status == 200 and "MeshCat" in resp.read().decode()
        stop_live_server(proc, int(match[2]))
    finally:
        reap(proc)


def test_view_errors_are_one_line(tmp_path, rotor_run) -> None:
    def view(path):
        return view_command(argparse.Namespace(path=str(path), html=str(tmp_path / "x.html"),
                                                     scale=None, speed=1.0))

    with pytest.raises(UsageError, match="no such file or directory"):
        view(tmp_path / "missing")
    with pytest.raises(UsageError, match="no result.npz in directory"):
        view(tmp_path)
    cm, r = rotor_run
    bare = mbs.Result(**{k: getattr(r, k) for k in ("t", "q", "qd", "qdd", "coord_names",
                                                    "velocity_names", "reactions",
                                                    "reaction_names")})
    bare.save(tmp_path / "bare.npz")
    with pytest.raises(UsageError, match="no model metadata"):
        view(tmp_path / "bare.npz")
    bare.meta = {"model": "no_such_model"}
    bare.save(tmp_path / "alien.npz")
    with pytest.raises(UsageError, match="'no_such_model'.*Valid models: .*rotor_column"):
        view(tmp_path / "alien.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(UsageError, match="cannot read a result"):
        view(tmp_path / "junk.npz")
    p = mbs_cli("view", str(tmp_path / "missing"))
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "no such file" in p.stderr


# ---------------------------------------------------------------------------------------------
# Flexible bodies drawn deformed
# ---------------------------------------------------------------------------------------------


def test_flexible_beam_drawn_deformed_follows_the_engine_kinematics(tmp_path) -> None:
    """The tip of the drawn beam (end of its last segment) equals the world position of a rigid
    marker body that the engine's kinematics carries on the tip node."""
    from mbs.models import rotating_beam

    model = rotating_beam.build(omega_s=6.0, axial_modes=0.0, bending_modes=2.0)
    model.add_body("tip_marker", mass=1e-6, inertia=(1e-9, 1e-9, 1e-9), parent="beam", node=20)
    cm = model.compile()
    r = mbs.simulate(cm, 8.0, dt_out=0.05, progress=False)
    anim = scene.result_animation(cm, r, scale=1.0)
    ends = vo.flex_segment_nodes(21)  # the 21 nodes of the beam, 12 segments drawn
    last = f"body/beam/seg{ends.size - 2:03d}"
    seg = anim.poses[last]
    half = 0.5 * 10.0 * (ends[-1] - ends[-2]) / 20
    tip_drawn = seg[:, :3, 3] + half * seg[:, :3, 2]
    ws = cm.new_workspace()
    ib = cm.body_index("tip_marker")
    tip_engine = np.array([(kinematics(cm.arrays, ws, q, v), ws.r[ib].copy())[1]
                           for q, v in zip(r.q, r.qd)])
    lag = np.abs(rotating_beam.tip_deflection(r, dict(model.params))[:, 1]).max()
    assert lag > 0.3  # the beam really bends (m)
    # segments keep their rest length, so the drawn tip is off by the chord shortening only
    assert np.abs(tip_drawn - tip_engine).max() < 0.02 * lag
    path = scene.export_result_html(cm, r, tmp_path / "beam.html", scale=1.0)
    (cmd,) = [c for c in embedded_commands(path.read_text()) if c["type"] == "set_animation"]
    assert sum("body/beam/seg" in a["path"] for a in cmd["animations"]) == ends.size - 1 == 12


def test_mode_shape_animation_moves_along_the_eigenvector(tmp_path) -> None:
    """Two masses on springs: the second mode (closed form, opposite phase) animated; the
    drawn displacements are amplitude·shape·cos θ at every keyframe."""
    from mbs.viz.scene import export_mode_html, mode_result

    m = mbs.Model("two masses")
    m.add_body("a", mass=1.0, joint=mbs.Prismatic(names=("x1",)))
    m.add_body("b", mass=1.0, parent="a", joint=mbs.Prismatic(names=("x2",)))
    m.add_coordinate_spring("k1", "x1", stiffness=100.0)
    m.add_coordinate_spring("k2", "x2", stiffness=100.0)
    cm = m.compile()
    # relative coordinates: K = diag(100, 100), M = [[2, 1], [1, 1]]
    w2, vecs = np.linalg.eig(np.linalg.solve([[2.0, 1.0], [1.0, 1.0]], np.diag([100.0, 100.0])))
    shape = vecs[:, np.argmax(w2)]
    r = mode_result(cm, shape, amplitude=0.3, frequency=1.0, cycles=1)
    theta = 2 * np.pi * r.t
    assert np.allclose(r.coord("x1"), 0.3 * shape[0] * np.cos(theta))
    anim = scene.result_animation(cm, r)
    pos_b = anim.poses["body/b/shape"][:, 0, 3]  # world x of the second mass
    assert np.allclose(pos_b, 0.3 * (shape[0] + shape[1]) * np.cos(theta), atol=1e-12)
    path = export_mode_html(cm, shape, tmp_path / "mode.html", amplitude=0.3)
    assert "set_animation" in path.read_text()
    with pytest.raises(ValueError, match="one entry per velocity coordinate"):
        mode_result(cm, [1.0])
