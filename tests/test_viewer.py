"""The viewer: scene data, keyframes, the offline page in a real browser, the live server.

The synthetic scene moves on closed-form paths; every check compares what the page holds (or
shows) with those formulas. Browser tests use the system Chromium through playwright and are
skipped, with the reason, when either is missing. Set ``MBS_SCREENSHOT=path.png`` to keep a
screenshot of the exported page, ``MBS_CONTROLS_SCREENSHOT=path.png`` one of its playback bar in
use (``docs/img/viewer_controls.png`` was made so).
"""

from __future__ import annotations

import base64
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
import trimesh
import umsgpack
from conftest import axis_rotation, launched, port_open, reap, stop_live_server
from scipy.spatial.transform import Rotation

from mbs.viz import geometry as g
from mbs.viz import viewer as v
from mbs.viz.html_export import _static_visualizer

# The system browser (Debian's `chromium` package); MBS_CHROMIUM overrides.
CHROMIUM = os.environ.get("MBS_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

# ---------------------------------------------------------------------------------------------
# A synthetic scene on known paths
# ---------------------------------------------------------------------------------------------

N_FRAMES = 50
DT = 0.04  # [s]
A_CART, F_CART = 0.6, 0.5  # cart: x = A sin(2π f t) [m], [Hz]
OMEGA_ROTOR = math.pi  # rotor spin about x [rad/s]
HUB = np.array([0.12, 0.0, 1.2])  # rotor centre [m]
R_WHEEL, OMEGA_ORBIT, OMEGA_ROLL = 0.9, 1.2, 4.0  # wheel orbit radius [m], rates [rad/s]
H_WHEEL = 0.15  # wheel centre height [m]
MOVING = ("cart", "rotor", "wheel")


def pose(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def exact_pose(name: str, t: float) -> np.ndarray:
    """Closed-form world pose of each moving object at time t."""
    if name == "cart":
        return pose(np.eye(3), [A_CART * math.sin(2 * math.pi * F_CART * t), 0.0, 0.1])
    if name == "rotor":
        return pose(axis_rotation("x", OMEGA_ROTOR * t), HUB)
    if name == "wheel":
        a = OMEGA_ORBIT * t
        centre = [R_WHEEL * math.cos(a), R_WHEEL * math.sin(a), H_WHEEL]
        return pose(axis_rotation("z", a) @ axis_rotation("x", OMEGA_ROLL * t), centre)
    raise KeyError(name)


def scene(n_frames: int = N_FRAMES, dt: float = DT):
    times = dt * np.arange(n_frames)
    tower = g.tube(0.12, 0.09, 1.2)
    tower.apply_translation([0.0, 0.0, 0.6])
    blades = []
    for k in range(3):
        blade = g.tapered_blade(0.55, 0.12, 0.05, 0.02, twist=0.3)
        blade.apply_transform(pose(axis_rotation("x", 2 * math.pi * k / 3), [0.0, 0.0, 0.0]))
        blades.append(blade)
    rotor = trimesh.util.concatenate([g.cylinder(0.06, 0.12, axis="x"), *blades])
    objects = [
        v.VisualObject("ground", g.ground_plane(3.0), (0.75, 0.75, 0.72)),
        v.VisualObject("tower", tower, (0.85, 0.85, 0.9)),
        v.VisualObject("cart", g.box([0.4, 0.25, 0.2]), (0.85, 0.25, 0.2)),
        v.VisualObject("rotor", rotor, (0.95, 0.95, 0.95)),
        v.VisualObject("wheel", g.cylinder(0.15, 0.08, axis="y"), (0.2, 0.45, 0.85), 0.9),
    ]
    poses = {name: np.stack([exact_pose(name, t) for t in times]) for name in MOVING}
    traces = {"wheel": poses["wheel"][:, :3, 3]}
    return objects, v.Animation(times, poses, traces)


def embedded_commands(page: str) -> list[dict]:
    """Decode the meshcat commands inlined in an exported page."""
    block = re.search(r"var commands = \[(.*?)\];", page, re.DOTALL)
    assert block is not None, "no embedded command list"
    return [umsgpack.unpackb(base64.b64decode(s)) for s in re.findall(r'"([^"]+)"', block[1])]


def embedded_commands_fetch(page: str) -> list[dict]:
    """The set_animation commands in a page made by meshcat's own server (fetch of data URLs)."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)
    commands = [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]
    return [c for c in commands if c["type"] == "set_animation"]


def track(clip: dict, name: str) -> tuple[np.ndarray, np.ndarray]:
    (tr,) = [t for t in clip["tracks"] if t["name"] == "." + name]
    keys = tr["keys"]
    return np.array([k["time"] for k in keys]), np.array([k["value"] for k in keys])


# ---------------------------------------------------------------------------------------------
# Data validation and keyframes
# ---------------------------------------------------------------------------------------------


def test_visual_object_and_animation_validate() -> None:
    box = g.box([1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="color"):
        v.VisualObject("a", box, (1.2, 0.0, 0.0))
    with pytest.raises(ValueError, match="opacity"):
        v.VisualObject("a", box, (1.0, 0.0, 0.0), opacity=0.0)
    with pytest.raises(ValueError, match="path"):
        v.VisualObject("/a", box)
    with pytest.raises(ValueError, match="strictly increasing"):
        v.Animation(np.array([0.0, 0.1, 0.1]), {})
    with pytest.raises(ValueError, match=r"\(F, 4, 4\)"):
        v.Animation(np.arange(3.0), {"a": np.zeros((2, 4, 4))})
    scaled = np.tile(np.diag([2.0, 1.0, 1.0, 1.0]), (3, 1, 1))
    with pytest.raises(ValueError, match="not a rotation"):
        v.Animation(np.arange(3.0), {"a": scaled})
    with pytest.raises(ValueError, match=r"traces\['p'\]"):
        v.Animation(np.arange(3.0), {}, {"p": np.zeros((3, 2))})


def test_scene_names_are_checked() -> None:
    box = g.box([1.0, 1.0, 1.0])
    anim = v.Animation(np.arange(2.0), {"tower": np.tile(np.eye(4), (2, 1, 1))})
    vis = _static_visualizer("t")
    with pytest.raises(ValueError, match=r"unknown object\(s\) \['tower'\].*valid names"):
        v.animation_to_meshcat(vis, [v.VisualObject("mast", box)], anim)
    with pytest.raises(ValueError, match="parent path"):
        objs = [v.VisualObject("tower", box), v.VisualObject("tower/seg03", box)]
        v.animation_to_meshcat(vis, objs, anim)
    with pytest.raises(ValueError, match="used twice"):
        v.animation_to_meshcat(vis, [v.VisualObject("tower", box)] * 2, anim)


def test_keyframes_respect_max_fps_and_keep_ends() -> None:
    t = np.linspace(0.0, 2.0, 2001)  # 1 kHz for 2 s
    for speed, fps in ((1.0, 30.0), (2.0, 30.0), (0.25, 12.0)):
        k = v.keyframe_indices(t, speed=speed, max_fps=fps)
        playback = 2.0 / speed
        assert k.indices[0] == 0 and k.indices[-1] == t.size - 1
        np.testing.assert_allclose(k.times, t[k.indices] / speed)
        assert np.all(np.diff(k.times) >= 1.0 / fps - 1e-9)
        assert 0.9 * playback * fps <= k.indices.size <= playback * fps + 1
    # Uniform 25 frames/s of playback with max_fps 10: every third frame (3 · 0.04 s >= 0.1 s),
    # the last frame taking the place of the last kept one (48 -> 49).
    k = v.keyframe_indices(DT * np.arange(N_FRAMES), max_fps=10.0)
    np.testing.assert_array_equal(k.indices, [*range(0, 46, 3), 49])
    # Slower than max_fps: every frame.
    np.testing.assert_array_equal(
        v.keyframe_indices(DT * np.arange(N_FRAMES)).indices, np.arange(N_FRAMES)
    )
    with pytest.raises(ValueError, match="speed"):
        v.keyframe_indices(t, speed=0.0)


def test_mode_shape_animation_cycles_at_apparent_frequency() -> None:
    amplitude = 0.3

    def frame(phase: float) -> dict:
        return {
            "tip": pose(axis_rotation("y", amplitude * math.sin(phase)),
                        [amplitude * math.sin(phase), 0.0, 1.0])
        }

    anim = v.mode_shape_animation(frame, frequency=0.5, cycles=3, frames_per_cycle=16)
    assert anim.n_frames == 3 * 16 + 1
    assert anim.duration == pytest.approx(3 / 0.5)
    k = np.arange(anim.n_frames)
    np.testing.assert_allclose(anim.times, k / 16 / 0.5)
    np.testing.assert_allclose(
        anim.poses["tip"][:, 0, 3], amplitude * np.sin(2 * np.pi * k / 16), atol=1e-15
    )
    np.testing.assert_allclose(anim.poses["tip"][-1], anim.poses["tip"][0], atol=1e-12)
    with pytest.raises(ValueError, match="same names"):
        v.mode_shape_animation(lambda ph: {"a": np.eye(4)} if ph == 0 else {"b": np.eye(4)})


def test_find_external_urls() -> None:
    page = (
        '<link href="https://fonts.googleapis.com/css?family=Roboto" rel="stylesheet">'
        '<script src="//cdn.example.org/three.js"></script>'
        "<style>@import 'theme.css'; body { background: url(//img.example.org/a.png) }</style>"
        '<svg xmlns="http://www.w3.org/2000/svg"></svg><script>new WebSocket(`ws://${location.host}`)'
        "</script>"
    )
    found = v.find_external_urls(page)
    assert "https://fonts.googleapis.com/css?family=Roboto" in found
    assert any("cdn.example.org" in u for u in found)
    assert any("img.example.org" in u for u in found)
    assert any("@import" in u for u in found)
    assert not any("w3.org" in u or "location.host" in u for u in found)


def test_playback_controls_carry_the_time_mapping() -> None:
    css, markup, script = v.playback_controls(0.5, 0.2)
    assert 'data-time-origin="0.5"' in markup and 'data-speed="0.2"' in markup
    assert "#mbs-controls" in css and "viewer.animator" in script
    assert v.find_external_urls(css + markup + script) == []
    with pytest.raises(ValueError, match="speed"):
        v.playback_controls(0.0, 0.0)
    with pytest.raises(ValueError, match="time_origin"):
        v.playback_controls(math.nan)


# ---------------------------------------------------------------------------------------------
# The exported page, decoded
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> Path:
    objects, anim = scene()
    path = tmp_path_factory.mktemp("html") / "viewer.html"
    out = v.export_html(objects, anim, path, title="mbs test scene")
    assert out == path
    return path


def test_export_is_self_contained_and_atomic(exported: Path) -> None:
    page = exported.read_text(encoding="utf-8")
    assert v.find_external_urls(page) == []
    assert "<title>mbs test scene</title>" in page
    assert "MeshCat" in page  # the viewer's JavaScript is inlined
    assert not re.search(r"<script[^>]+src=", page)
    assert [p.name for p in exported.parent.iterdir()] == ["viewer.html"]  # no temporary left
    assert exported.stat().st_mode & 0o777 == 0o644


def test_failed_export_keeps_previous_file(tmp_path, monkeypatch) -> None:
    objects, anim = scene(n_frames=5)
    path = tmp_path / "viewer.html"
    path.write_text("previous")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        v.export_html(objects, anim, path)
    assert path.read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["viewer.html"]
    with pytest.raises(FileNotFoundError, match="directory does not exist"):
        v.export_html(objects, anim, tmp_path / "missing" / "viewer.html")


def test_embedded_scene_matches_closed_form(exported: Path) -> None:
    commands = embedded_commands(exported.read_text(encoding="utf-8"))
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    for name in ("ground", "tower", *MOVING):
        assert f"/meshcat/bodies/{name}" in objects
    (trace,) = [c for c in commands if c["path"] == "/meshcat/traces/wheel"]
    assert trace["object"]["object"]["type"] == "Line"
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert sorted(clips) == sorted(f"/meshcat/bodies/{n}" for n in MOVING)
    t_exact = DT * np.arange(N_FRAMES)
    for name in MOVING:
        clip = clips[f"/meshcat/bodies/{name}"]
        frames, positions = track(clip, "position")
        frames_q, quats = track(clip, "quaternion")
        assert frames.size == N_FRAMES  # 25 frames/s of playback < max_fps = 30: all kept
        np.testing.assert_allclose(frames / clip["fps"], t_exact, atol=1e-12)
        np.testing.assert_array_equal(frames_q, frames)
        for k, t in enumerate(t_exact):
            T = exact_pose(name, t)
            np.testing.assert_allclose(positions[k], T[:3, 3], atol=1e-12)
            R = Rotation.from_quat(quats[k]).as_matrix()  # (x, y, z, w), three.js order
            np.testing.assert_allclose(R, T[:3, :3], atol=1e-12)


def test_speed_and_max_fps_reach_the_page(tmp_path) -> None:
    objects, anim = scene()
    path = v.export_html(objects, anim, tmp_path / "slow.html", speed=0.5, max_fps=10.0)
    (cmd,) = [c for c in embedded_commands(path.read_text()) if c["type"] == "set_animation"]
    clip = cmd["animations"][0]["clip"]
    frames, _ = track(clip, "position")
    # Half speed: 12.5 frames/s of playback; 1/10 s between keyframes means every other frame,
    # the last frame (49) taking the place of the last kept one (48).
    expected = DT * np.array([*range(0, 47, 2), 49]) / 0.5
    np.testing.assert_allclose(frames / clip["fps"], expected, atol=1e-12)
    assert cmd["options"]["repetitions"] == 1


# ---------------------------------------------------------------------------------------------
# The exported page in a real browser
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium, or set MBS_CHROMIUM)")
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="playwright is not installed (pip install playwright)"
    )
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


class PageLog:
    """Everything a page did that a test may forbid."""

    def __init__(self, page, allowed_prefixes: tuple[str, ...]) -> None:
        self.console_errors: list[str] = []
        self.page_errors: list[str] = []
        self.requests: list[str] = []
        self.foreign: list[str] = []
        self.websockets: list[str] = []
        self.allowed = allowed_prefixes
        page.on("console", self._console)
        page.on("pageerror", lambda e: self.page_errors.append(str(e)))
        page.on("websocket", lambda ws: self.websockets.append(ws.url))
        page.route("**/*", self._route)

    def _console(self, msg) -> None:
        if msg.type == "error":
            self.console_errors.append(msg.text)

    def _route(self, route) -> None:
        url = route.request.url
        self.requests.append(url)
        if url.startswith(self.allowed):
            route.continue_()
        else:
            self.foreign.append(url)
            route.abort()


def screenshot_array(page) -> np.ndarray:
    from io import BytesIO

    from PIL import Image

    return np.asarray(Image.open(BytesIO(page.screenshot())).convert("RGB"), dtype=float)


def render_settled(page) -> None:
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def test_exported_page_in_browser(browser, exported: Path) -> None:
    page = browser.new_page(viewport={"width": 960, "height": 600})
    url = exported.as_uri()
    log = PageLog(page, (url,))
    page.goto(url)
    page.wait_for_function("() => window.viewer && viewer.animator.actions.length > 0")
    render_settled(page)

    # Animation as loaded by meshcat: one action per moving object, every frame a keyframe,
    # the time slider spanning the playback time, play / pause in the GUI.
    info = page.evaluate(
        """() => ({
            n: viewer.animator.actions.length,
            duration: viewer.animator.duration,
            keys: viewer.animator.actions.map(a => a.getClip().tracks.map(t => t.times.length)),
            slider_max: viewer.animator.time_scrubber.__max,
            controls: Array.from(document.querySelectorAll('.dg .property-name'))
                           .map(e => e.textContent),
        })"""
    )
    assert info["n"] == len(MOVING)
    assert info["keys"] == [[N_FRAMES, N_FRAMES]] * len(MOVING)
    assert info["duration"] == pytest.approx(DT * (N_FRAMES - 1), rel=1e-6)
    assert info["slider_max"] == pytest.approx(info["duration"])
    for control in ("play", "pause", "reset", "time"):
        assert control in info["controls"]

    # Seek with meshcat's own slider logic and read the poses back from the three.js scene.
    page.evaluate("() => viewer.animator.pause()")
    for k in (0, 17, 33, N_FRAMES - 1):
        t = DT * k
        got = page.evaluate(
            """([t, names]) => { viewer.animator.seek(t);
                return names.map(n => {
                    const o = viewer.scene_tree.find(['meshcat', 'bodies', n]).object;
                    return [o.position.toArray(), o.quaternion.toArray()]; }); }""",
            [t, list(MOVING)],
        )
        for name, (p, q) in zip(MOVING, got, strict=True):
            T = exact_pose(name, t)
            np.testing.assert_allclose(p, T[:3, 3], atol=2e-6, err_msg=f"{name} at t={t}")
            R = Rotation.from_quat(q).as_matrix()
            np.testing.assert_allclose(R, T[:3, :3], atol=2e-6, err_msg=f"{name} at t={t}")

    # The WebGL canvas shows the scene: not a flat image, and hiding the bodies changes it.
    page.evaluate(f"() => viewer.animator.seek({DT * 12})")
    render_settled(page)
    shot = page.screenshot()
    if os.environ.get("MBS_SCREENSHOT"):
        Path(os.environ["MBS_SCREENSHOT"]).write_bytes(shot)
    with_bodies = screenshot_array(page)
    assert with_bodies.std(axis=(0, 1)).mean() > 10.0
    page.evaluate(
        "() => { viewer.scene_tree.find(['meshcat', 'bodies']).object.visible = false;"
        " viewer.set_dirty(); }"
    )
    render_settled(page)
    without = screenshot_array(page)
    changed = np.abs(with_bodies - without).max(axis=2) > 30.0
    assert changed.mean() > 0.01, f"only {changed.mean():.2%} of pixels show the bodies"

    assert log.page_errors == []
    assert log.console_errors == []
    assert log.foreign == [], f"page tried to load {log.foreign}"
    assert not any(r.startswith(("http:", "https:")) for r in log.requests)
    assert set(log.requests) == {url}
    assert log.websockets == []
    page.close()


def test_looping_mode_shape_page_in_browser(browser, tmp_path) -> None:
    """A mode-shape animation exported with loop=True repeats forever in meshcat's player."""

    def frame(phase: float) -> dict:
        return {"cart": pose(np.eye(3), [0.2 * math.sin(phase), 0.0, 0.1])}

    anim = v.mode_shape_animation(frame, frequency=1.0, cycles=1, frames_per_cycle=20)
    objects = [v.VisualObject("cart", g.box([0.4, 0.25, 0.2]))]
    path = v.export_html(objects, anim, tmp_path / "mode.html", loop=True)
    page = browser.new_page(viewport={"width": 480, "height": 320})
    log = PageLog(page, (path.as_uri(),))
    page.goto(path.as_uri())
    page.wait_for_function("() => window.viewer && viewer.animator.actions.length > 0")
    action = page.evaluate(
        """() => { const a = viewer.animator.actions[0];
            return {reps: a.repetitions === Infinity, loop: a.loop,
                    playing: viewer.animator.playing, duration: viewer.animator.duration}; }"""
    )
    assert action["reps"] and action["playing"]
    assert action["loop"] == 2201  # THREE.LoopRepeat
    assert action["duration"] == pytest.approx(1.0, rel=1e-6)  # one cycle at 1 Hz
    assert log.page_errors == [] and log.console_errors == [] and log.foreign == []
    page.close()


READOUT = re.compile(r"t = (-?\d+\.\d\d) s")


def readout(page) -> float:
    """The model time on the page's playback bar [s]."""
    text = page.locator("#mbs-time").text_content()
    match = READOUT.fullmatch(text)
    assert match, f"read-out {text!r} is not 't = <seconds> s'"
    return float(match[1])


def wait_readout(page, condition: str, value: float) -> None:
    """Wait (up to 20 s of the browser's time) until ``readout <condition> value``."""
    page.wait_for_function(
        f"""(v) => {{ const m = /^t = (-?[0-9.]+) s$/.exec(
                document.getElementById('mbs-time').textContent);
            return m !== null && parseFloat(m[1]) {condition} v; }}""",
        arg=value,
        timeout=20_000,
    )


def wait_frames(page, n: int = 10) -> None:
    """Let the page draw ``n`` animation frames."""
    page.evaluate(
        """(n) => new Promise(r => { const f = k => k ? requestAnimationFrame(() => f(k - 1))
                                                     : r(); f(n); })""",
        n,
    )


def test_playback_bar_in_browser(browser, tmp_path) -> None:
    """The page opens with a visible play/pause button, time slider and model-time read-out
    that drive meshcat's animation: play advances the time, pause holds it, the slider seeks."""
    T0, SPEED = 0.5, 0.2  # model time of the first frame [s]; playback at a fifth of real time
    objects, anim = scene()
    anim = v.Animation(anim.times + T0, anim.poses, anim.traces)
    t_end = T0 + DT * (N_FRAMES - 1)
    path = v.export_html(objects, anim, tmp_path / "controls.html", speed=SPEED)
    page = browser.new_page(viewport={"width": 960, "height": 600})
    log = PageLog(page, (path.as_uri(),))
    page.goto(path.as_uri())
    page.wait_for_function("() => window.viewer && viewer.animator.actions.length > 0")

    bar = page.get_by_role("group", name="Playback")
    slider = page.get_by_role("slider", name="Time")
    assert bar.is_visible() and slider.is_visible()
    box = bar.bounding_box()
    assert box["y"] + box["height"] <= 600 and box["y"] > 300  # at the bottom, in view
    # the slider spans the playback time: the model time divided by the speed
    assert float(slider.evaluate("e => e.max")) == pytest.approx((t_end - T0) / SPEED, rel=1e-6)

    def cart_x() -> float:
        return page.evaluate(
            "() => viewer.scene_tree.find(['meshcat', 'bodies', 'cart']).object.position.x"
        )

    # Autoplay: the button offers Pause. Pausing holds the time.
    page.get_by_role("button", name="Pause").click()
    play = page.get_by_role("button", name="Play")
    assert play.is_visible()
    assert page.evaluate("() => viewer.animator.playing") is False
    held = readout(page)
    page.wait_for_timeout(300)
    wait_frames(page)
    assert readout(page) == held

    # The slider seeks: Home and End go to the first and last frame (model time on the
    # read-out, the scene at the closed-form poses).
    slider.press("Home")
    assert readout(page) == pytest.approx(T0, abs=1e-9)
    assert cart_x() == pytest.approx(exact_pose("cart", 0.0)[0, 3], abs=2e-6)
    slider.press("End")
    assert readout(page) == pytest.approx(round(t_end, 2), abs=1e-9)
    assert cart_x() == pytest.approx(exact_pose("cart", t_end - T0)[0, 3], abs=2e-6)
    # A click in the slider's middle seeks to about half way.
    s_box = slider.bounding_box()
    page.mouse.click(s_box["x"] + 0.5 * s_box["width"], s_box["y"] + 0.5 * s_box["height"])
    middle = readout(page)
    assert T0 + 0.4 * (t_end - T0) < middle < T0 + 0.6 * (t_end - T0)
    tau = page.evaluate("() => viewer.animator.actions[0].time")
    assert T0 + SPEED * tau == pytest.approx(middle, abs=0.006)

    # Play from there: the read-out advances, read twice.
    play.click()
    assert page.get_by_role("button", name="Pause").is_visible()
    wait_readout(page, ">", middle)
    first = readout(page)
    wait_readout(page, ">", first)
    second = readout(page)
    assert middle < first < second <= t_end
    page.get_by_role("button", name="Pause").click()
    held = readout(page)
    assert held >= second
    page.wait_for_timeout(300)
    wait_frames(page)
    assert readout(page) == held

    # Play at the end starts again from the beginning.
    slider.press("End")
    play.click()
    wait_readout(page, "<", t_end - 0.2)
    page.get_by_role("button", name="Pause").click()

    # The picture of the bar in use (docs/img/viewer_controls.png).
    slider.press("Home")
    for _ in range(20):
        slider.press("ArrowRight")  # the range input's keyboard steps
    slider.blur()
    page.mouse.move(5, 5)  # no hover on the bar
    render_settled(page)
    if os.environ.get("MBS_CONTROLS_SCREENSHOT"):
        Path(os.environ["MBS_CONTROLS_SCREENSHOT"]).write_bytes(page.screenshot())
    assert log.page_errors == [] and log.console_errors == [] and log.foreign == []
    page.close()


# ---------------------------------------------------------------------------------------------
# The live meshcat server
# ---------------------------------------------------------------------------------------------


def process_alive(pid: int) -> bool:
    """Whether ``pid`` is a live process (a zombie awaiting its reaper counts as gone)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    if stat.exists():
        try:
            return stat.read_text().rsplit(")", 1)[1].split()[0] != "Z"
        except (OSError, IndexError):
            return False
    return True


def listening_addresses(port: int) -> set[str]:
    """Local IPv4 addresses (hex, as in /proc/net/tcp) listening on ``port``."""
    found = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        fields = line.split()
        addr, hexport = fields[1].split(":")
        if int(hexport, 16) == port and fields[3] == "0A":  # 0A = LISTEN
            found.add(addr)
    return found


def test_live_server_serves_on_loopback_and_stops() -> None:
    objects, anim = scene(n_frames=10)
    with v.serve(objects, anim) as live:
        assert live.running
        assert live.url.startswith("http://127.0.0.1:") and live.url.endswith("/static/")
        with urllib.request.urlopen(live.url, timeout=10) as r:
            assert r.status == 200
            assert "MeshCat" in r.read().decode()
        if os.path.exists("/proc/net/tcp"):
            assert listening_addresses(live.port) == {"0100007F"}  # 127.0.0.1 only
        zmq_port = int(live.zmq_url.rsplit(":", 1)[1])
        assert live.zmq_url.startswith("tcp://127.0.0.1:")
        # The server holds the scene: its own static page carries the three animated clips.
        (cmd,) = embedded_commands_fetch(live.vis.static_html())
        assert sorted(a["path"] for a in cmd["animations"]) == sorted(
            f"/meshcat/bodies/{n}" for n in MOVING
        )
        pid, port = live.process.pid, live.port
    assert not live.running
    assert live.process.returncode == 0
    assert not process_alive(pid)
    assert not port_open(port)
    assert not port_open(zmq_port)
    live.close()  # idempotent


def test_live_page_gets_the_scene_over_websocket(browser) -> None:
    objects, anim = scene(n_frames=10)
    with v.serve(objects, anim) as live:
        page = browser.new_page()
        origin = live.url.rsplit("/static/", 1)[0] + "/"
        log = PageLog(page, (origin,))
        page.goto(live.url)
        page.wait_for_function(
            f"() => window.viewer && viewer.animator.actions.length === {len(MOVING)}"
        )
        keys = page.evaluate(
            "() => viewer.animator.actions.map(a => a.getClip().tracks[0].times.length)"
        )
        assert keys == [10] * len(MOVING)
        # The live page has the playback bar too.
        slider = page.get_by_role("slider", name="Time")
        assert page.get_by_role("group", name="Playback").is_visible()
        assert page.get_by_role("button", name=re.compile("^(Play|Pause)$")).is_visible()
        slider.press("End")
        assert readout(page) == pytest.approx(round(DT * 9, 2), abs=1e-9)
        slider.press("Home")
        assert readout(page) == 0.0
        assert log.page_errors == [] and log.foreign == []
        assert log.websockets == ["ws://" + origin.split("//", 1)[1]]
        page.close()


def test_serve_reports_a_busy_port() -> None:
    objects, anim = scene(n_frames=3)
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(RuntimeError, match="did not start"):
            v.serve(objects, anim, port=port)
    with pytest.raises(ValueError, match="port"):
        v.serve(objects, anim, port=70000)


SERVE_FOREVER = """
import sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from mbs.viz.geometry import box
from mbs.viz.viewer import Animation, VisualObject, serve_forever
poses = np.tile(np.eye(4), (5, 1, 1))
poses[:, 0, 3] = np.linspace(0.0, 1.0, 5)
objects = [VisualObject("cart", box([0.4, 0.2, 0.2]))]
serve_forever(objects, Animation(np.arange(5.0), {"cart": poses}))
"""


@pytest.mark.parametrize(
    "inherited, stop", [("default", "SIGINT"), ("ignored", "SIGINT"), ("ignored", "SIGTERM")]
)
def test_serve_forever_prints_url_and_stops_on_ctrl_c(inherited, stop) -> None:
    """Ctrl-C (SIGINT) or SIGTERM stops the server with exit code 0, also when the process was
    started with SIGINT ignored."""
    root = str(Path(__file__).resolve().parents[1])
    proc = subprocess.Popen(
        launched([sys.executable, "-u", "-c", SERVE_FOREVER, root], inherited),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        match = re.search(r"(http://127\.0\.0\.1:(\d+)/static/)", line)
        assert match, f"no URL in {line!r}; stderr: {proc.stderr.read() if proc.poll() else ''}"
        with urllib.request.urlopen(match[1], timeout=10) as r:
            assert r.status == 200
        stop_live_server(proc, int(match[2]), getattr(signal, stop))
    finally:
        reap(proc)


SERVE_THEN_DIE = """
import sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
from mbs.viz.geometry import box
from mbs.viz.viewer import Animation, VisualObject, serve
live = serve([VisualObject("cart", box([0.4, 0.2, 0.2]))], Animation(np.arange(2.0), {}))
print(live.url, live.process.pid, flush=True)
time.sleep(60)
"""


def test_server_exits_when_its_parent_is_killed() -> None:
    """A parent killed without cleanup (SIGKILL) leaves no server behind."""
    root = str(Path(__file__).resolve().parents[1])
    proc = subprocess.Popen(
        [sys.executable, "-u", "-c", SERVE_THEN_DIE, root], stdout=subprocess.PIPE, text=True
    )
    try:
        url, pid = proc.stdout.readline().split()
        port = int(re.search(r":(\d+)/", url)[1])
        assert port_open(port)
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
    deadline = time.monotonic() + 10.0
    while port_open(port) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not port_open(port)
    while process_alive(int(pid)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not process_alive(int(pid)), f"server process {pid} outlived its parent"
