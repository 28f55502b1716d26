"""The Studio end to end, in a real browser: Playwright driving Debian's chromium (headless,
software WebGL), as `.ci/run` installs it. Each step is checked in the design file or the files on
disk, and a screenshot of each mode is checked not blank.

Clicks land where the tab's own camera (as the browser reports it to the server, once it has
stopped moving) projects the part, handle or stitch, so they hit what a designer would click; a
handle is pressed only where the tab's picture shows it. Every wait is on a condition, with a
generous limit (the suite runs two at a time on two shared cores): a click on a part is made
again until the tab has selected it, since the scene may still be on its way."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import ROOT
from handloom.design_file import load_design, save_design
from handloom.grammar.derivation import derive
from handloom.studio.scene import SCALE
from handloom.studio.server import Studio
from handloom.studio.state import StudioState
from handloom.studio.tab_view import TabView
from studio_helpers import free_port

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
]  # fmt: skip
VIEW = {"width": 1280, "height": 800}
SLOW = 120.0  # s: the longest wait for the browser (a loaded machine, software WebGL)
pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)"
)


@pytest.fixture
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:  # Playwright gives each launch a fresh profile of its own
        launched = p.chromium.launch(executable_path=str(CHROMIUM), args=FLAGS)
        yield launched
        launched.close()


@contextmanager
def _studio(path: Path) -> Iterator[Studio]:
    """The Studio in this process, so a test can read each tab's camera."""
    made = Studio(StudioState.open(path), port=free_port())
    try:
        yield made
    finally:
        made.stop()


def _open(browser, url: str, studio: Studio | None = None):
    """A new tab on the Studio; with ``studio``, once the tab's own view is built and the
    tab has said where its camera is."""
    known = set(studio.views) if studio is not None else set()
    page = browser.new_page(viewport=VIEW)
    page.set_default_timeout(SLOW * 1000)  # a click waits as long as any other wait here
    page.goto(url)
    page.wait_for_selector("canvas", timeout=SLOW * 1000)
    page.get_by_text("handloom Studio").first.wait_for(timeout=SLOW * 1000)
    if studio is not None:
        _wait(lambda: set(studio.views) - known, "the tab's view")
        _camera(_newest(studio))
    return page


def _newest(studio: Studio) -> TabView:
    """The view of the tab opened last."""
    _wait(lambda: bool(studio.views), "a tab to connect")
    return studio.views[max(studio.views)]


def _not_blank(page, path: Path, picture: str | None = None) -> None:
    """Screenshot the page and check the scene is not blank; with HANDLOOM_UPDATE_DOCS=1
    (``make docs``), the screenshot also becomes docs/images/``picture``."""
    page.screenshot(path=str(path))
    from PIL import Image

    pixels = np.asarray(Image.open(path).convert("L"), dtype=float)
    scene = pixels[200:, 100:900]  # leave out the software-WebGL notice and the panel
    assert scene.std() > 5, f"{path.name} is blank"
    if picture is not None and os.environ.get("HANDLOOM_UPDATE_DOCS") == "1":
        notice = page.get_by_text("Software WebGL rendering detected")
        if notice.count():  # the notice's close button, for a clean picture
            notice.locator("xpath=../..").get_by_role("button").first.click()
            notice.wait_for(state="hidden", timeout=SLOW * 1000)
        page.screenshot(path=str(ROOT / "docs" / "images" / picture))


def _wait(condition: Callable[[], object], what: str, timeout: float = SLOW) -> None:
    deadline = time.time() + timeout
    while not condition():
        assert time.time() < deadline, f"timed out waiting for {what}"
        time.sleep(0.1)


def _camera(view: TabView):
    """A tab's camera, once the browser has reported it."""
    client = view.client
    assert client is not None, "a tab's view"
    _wait(lambda: client.camera.image_height > 0, "the tab's camera")
    return client.camera


def _settled_camera(view: TabView, still: float = 0.5) -> SimpleNamespace:
    """A tab's camera once the browser has said nothing new of it for ``still`` seconds (the
    browser reports each change; a camera on its way to a new framing is not yet where the
    picture will be), as it was at that moment."""
    camera = _camera(view)
    _wait(lambda: time.time() - camera.update_timestamp >= still, "the tab's camera to settle")
    return SimpleNamespace(
        position=np.array(camera.position), wxyz=np.array(camera.wxyz), fov=float(camera.fov),
        image_width=camera.image_width, image_height=camera.image_height,
    )  # fmt: skip


def _on_screen(
    view: TabView, point_mm: np.ndarray, camera: SimpleNamespace | None = None
) -> tuple[float, float]:
    """Where a point of the hand (mm) is in a tab (pixels; OpenCV camera axes), as the tab's
    ``camera`` (by default its latest) sees it."""
    import viser.transforms as tf

    camera = _camera(view) if camera is None else camera
    local = tf.SO3(camera.wxyz).as_matrix().T @ (point_mm * SCALE - camera.position)
    focal = (camera.image_height / 2) / np.tan(camera.fov / 2)
    x = camera.image_width / 2 + focal * local[0] / local[2]
    y = camera.image_height / 2 + focal * local[1] / local[2]
    return float(x), float(y)


def _visible(
    view: TabView, candidates: np.ndarray, owner: str, camera: SimpleNamespace | None = None
) -> np.ndarray:
    """The first of ``candidates`` (mm) that a tab sees unhidden, on ``owner`` (a part's
    piece name, or "cover"), found by casting the camera's rays at everything it draws."""
    import trimesh

    drawn = view.cache.meshes(view.state.assembly, view.state.shape.points)
    pieces = {m.node: trimesh.Trimesh(m.vertices, m.faces, process=False) for m in drawn}
    if view.touch.shown is not None:
        pieces["cover"] = view.touch.shown[1]
    names = list(pieces)
    scene = trimesh.util.concatenate([pieces[n] for n in names])
    owners = np.repeat(np.arange(len(names)), [len(pieces[n].faces) for n in names])
    eye = (_camera(view) if camera is None else camera).position / SCALE
    rays = trimesh.ray.ray_triangle.RayMeshIntersector(scene)
    for first in range(0, len(candidates), 64):  # a few at a time: the first seen is enough
        batch = candidates[first : first + 64]
        directions = batch - eye
        directions /= np.linalg.norm(directions, axis=1)[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):  # sliver triangles: no hit there
            hits = rays.intersects_first(np.repeat(eye[None], len(batch), axis=0), directions)
        for point, face in zip(batch, hits, strict=True):
            if face >= 0 and names[owners[face]] == owner:
                return np.asarray(point)
    raise AssertionError(f"no point of {owner} is in view")


def _click_part(page, view: TabView, node: str) -> None:
    """Click a part in a tab, again until the tab has selected it (the part may not be drawn
    in the browser yet), and wait for the page to say so."""
    deadline = time.time() + SLOW
    while True:
        assert not view.closed, "the tab's connection closed (it came back as a new tab)"
        state = view.state
        mesh = next(m for m in view.cache.meshes(state.assembly, state.shape.points)
                    if m.node == f"{node} body")  # fmt: skip
        centre = mesh.vertices.mean(axis=0)
        # points a little inside the part, nearest its centre first: the ray meets its surface
        candidates = centre + 0.9 * (mesh.vertices - centre)
        candidates = candidates[np.argsort(np.linalg.norm(mesh.vertices - centre, axis=1))]
        camera = _settled_camera(view)
        seen = _visible(view, candidates, f"{node} body", camera)
        page.mouse.click(*_on_screen(view, seen, camera))
        clicked = time.time()
        while view.selected != node and time.time() < min(clicked + 10, deadline):
            time.sleep(0.1)
        if view.selected == node:
            break
        assert time.time() < deadline, f"clicks on {node} never selected it"
    page.get_by_text(f"Selected {node}").wait_for(timeout=SLOW * 1000)


X_ARROW = np.array([255.0, 32.0, 96.0])  # #ff2060: a handle's x arrow (drei's PivotControls)
AWAY = (VIEW["width"] / 2, 4.0)  # the view's top edge: the mouse hovers on no handle there


def _drawn_arrow(picture: Path, origin: np.ndarray, tip: np.ndarray) -> np.ndarray | None:
    """Where a tab's screenshot shows a handle's x arrow near where the camera puts it (from
    ``origin`` to ``tip``, pixels): the arrow's pixel nearest 0.7 of the way along, or None
    if the picture shows no arrow there (not drawn yet, or hidden)."""
    from PIL import Image

    pixels = np.asarray(Image.open(picture).convert("RGB"), dtype=float)
    length = float(np.linalg.norm(tip - origin))
    reach = max(4.0, 0.3 * length)  # pixels off the line that still count as the arrow
    ys, xs = np.nonzero(np.linalg.norm(pixels - X_ARROW, axis=2) < 70.0)
    found = np.stack([xs, ys], axis=1).astype(float)
    along = (found - origin) @ (tip - origin) / length**2  # 0 at the origin, 1 at the tip
    foot = origin + np.clip(along, 0.3, 1.0)[:, None] * (tip - origin)  # past the centre's clutter
    on_arrow = found[
        (along > 0.3) & (along < 1.05) & (np.linalg.norm(found - foot, axis=1) < reach)
    ]
    if not len(on_arrow):
        return None
    aim = origin + 0.7 * (tip - origin)
    return np.asarray(on_arrow[np.argmin(np.linalg.norm(on_arrow - aim, axis=1))] + 0.5)


# whether the page gave the mouse to a 3D handle: drei's gizmos capture the pointer on the
# canvas in their own pointerdown (a press on a part, or on nothing, captures nothing); the
# mouse is Chromium's pointer 1
HELD_BY_A_HANDLE = (
    "() => [...document.querySelectorAll('canvas')].some(c => c.hasPointerCapture(1))"
)
LOOKS = 3  # screenshots that must miss the arrow (past SLOW) before it is called never drawn
PRESSES = 4  # presses where the arrow is drawn that may take no handle before the test fails


def _grab(page, view: TabView, vertex: int, evidence: Path) -> tuple[np.ndarray, np.ndarray]:
    """Press the mouse on a handle's x arrow, held, until the tab says the drag began:
    (where the mouse went down, the screen direction outward from the other points, one pixel
    long). The press is made only where a screenshot (kept in ``evidence``) shows the arrow,
    near where the tab's settled camera puts it (looked at again until it does: the handle may
    not be drawn yet). It is made with Shift held and not moved until the drag began, so a
    press that misses is harmless: a part's click takes no modifier (the press selects
    nothing), the camera turns only on a move, and the handle drags the same.

    Whether a press took a handle is asked of the page once the browser has handled it (a
    handle holds the pointer), not guessed from the server's silence after a fixed time: on a
    loaded machine the drag's start reaches the server seconds after the press, and a press
    given up too soon is let go and made again, each try (a screenshot takes 15-25 s at a load
    of 12 on two cores) as slow as the last. A press that took the handle is waited for at
    the server (its drag's start) as long as any other wait; the arrow is looked for at least
    ``LOOKS`` times, however slow each look."""
    state = view.state
    deadline = time.time() + SLOW
    tries: list[str] = []
    presses = 0
    while True:
        assert not view.closed, f"the tab's connection closed (it came back as a new tab); {tries}"
        assert vertex in view.shape.handles, f"the handle of {vertex} is gone; {tries}"
        _wait(lambda: view.shape.dragging is None, "the last drag to end")
        camera = _settled_camera(view)
        start = state.shape.points[vertex]
        size = view.shape.sizes[vertex] / SCALE  # mm: the handle's arrow length
        origin = np.array(_on_screen(view, start, camera))
        tip = np.array(_on_screen(view, start + np.array([size, 0.0, 0.0]), camera))
        page.mouse.move(*AWAY)  # a handle under the mouse is drawn in its hover colour
        picture = evidence / f"grab-{vertex}-{len(tries) + 1}.png"
        page.screenshot(path=str(picture))
        grip = _drawn_arrow(picture, origin, tip)
        tries.append(f"{picture.name}: the arrow from {origin.round(1)} to {tip.round(1)} "
                     f"(camera at {camera.position.round(4)}), drawn at {grip}")  # fmt: skip
        if grip is None:  # not drawn yet, or not where the camera puts it
            assert time.time() < deadline or len(tries) < LOOKS, (
                f"the handle's arrow was never drawn where the camera puts it: {tries}"
            )
            time.sleep(0.5)
            continue
        page.mouse.move(*grip)
        page.keyboard.down("Shift")
        page.mouse.down()  # returns once the page has handled the press
        held = page.evaluate(HELD_BY_A_HANDLE)
        page.keyboard.up("Shift")
        if held:
            _wait(lambda: view.shape.dragging is not None, "the drag's start at the server")
            if view.shape.dragging == vertex:
                outward = 1.0 if start[0] > state.shape.points[:, 0].mean() else -1.0
                return grip, outward * (tip - origin) / np.linalg.norm(tip - origin)
            tries[-1] += f", took the handle of {view.shape.dragging}"
        else:
            tries[-1] += ", the press took no handle"
        page.mouse.up()  # it missed (or took a handle in front): nothing moved
        presses += 1
        assert presses < PRESSES, f"the handle was never grabbed: {tries}"


def _choose_rule(page, rule: str, preview: str, option: str | None = None) -> None:
    """Choose a rule from the list (by its name and part, "Rf15 at S4"), and one of its
    options if given, and wait for its preview to say ``preview``."""
    page.get_by_label("Rule").click()
    page.get_by_role("option", name=re.compile(f"^{re.escape(rule)}")).click()
    if option is not None:
        page.get_by_label("Options").click()
        page.get_by_role("option", name=re.compile(f"^{re.escape(option)}")).click()
    page.get_by_text(re.compile(f"Preview: .*{preview}")).wait_for(timeout=SLOW * 1000)


def _save(page, path: Path) -> dict:
    before = path.stat().st_mtime_ns if path.exists() else 0
    page.get_by_role("button", name="Save").click()
    _wait(lambda: path.exists() and path.stat().st_mtime_ns != before, "the file to be saved")
    return dict(json.loads(path.read_text()))


def _wing_screw_but_two_rules(path: Path) -> list[dict]:
    """The wing screw hand with its last finger rule and the palm's closing still to apply."""
    design, _ = load_design(ROOT / "examples" / "wing_screw.json")
    save_design(path, derive(design.grammar, design.steps[:-2]))
    return list(json.loads((ROOT / "examples" / "wing_screw.json").read_text())["derivation"])


def test_grow_a_paper_hand_by_clicking_with_two_tabs_open(browser, tmp_path):
    path = tmp_path / "wing_screw.json"
    paper = _wing_screw_but_two_rules(path)
    with _studio(path) as studio:
        other_tab = _open(browser, studio.url, studio)
        page = _open(browser, studio.url, studio)
        view = _newest(studio)
        _click_part(page, view, "S4")  # the open end of the finger, green
        _choose_rule(page, "Rf15 at S4", "turns S4 into s4")
        # (a preview asked for again, by the options' list, clears and redraws it: wait for it)
        _wait(lambda: bool(view.grammar.preview_handles), "the preview to be drawn")
        _not_blank(page, tmp_path / "grammar-preview.png")
        page.get_by_role("button", name="Apply rule").click()
        page.get_by_text(re.compile("applied Rf15")).wait_for(timeout=SLOW * 1000)
        # the other tab sees the same design
        other_tab.get_by_text(re.compile("applied Rf15")).wait_for(timeout=SLOW * 1000)
        other_tab.get_by_text(re.compile(r"\d+ parts, 1 open")).wait_for(timeout=SLOW * 1000)
        cell = next(n.name for n in studio.state.current.design.nodes.values() if n.cell)
        _click_part(page, view, cell)  # a palm cell also offers closing the palm
        _choose_rule(page, "Rf2 at P", "closes the palm")
        page.get_by_role("button", name="Apply rule").click()
        page.get_by_text(re.compile("applied Rf2")).wait_for(timeout=SLOW * 1000)
        saved = _save(page, path)
        assert saved["derivation"] == paper, "the paper's own hand, grown in the browser"
        _not_blank(other_tab, tmp_path / "grammar-other-tab.png")
        page.get_by_role("button", name="Undo").click()
        page.get_by_text(re.compile("undid Rf2")).wait_for(timeout=SLOW * 1000)
        assert _save(page, path)["derivation"] == paper[:-1]


def test_reshape_sense_undo_save_and_export_a_paper_hand(browser, tmp_path):
    path = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", path)
    with _studio(path) as studio:
        page = _open(browser, studio.url, studio)
        view = _newest(studio)
        state = studio.state
        page.get_by_role("tab", name="Shape").click()
        _click_part(page, view, "t12")  # a fingertip without its cover drawn
        page.get_by_text("Show the cage's handles").click()
        _wait(lambda: len(view.shape.handles) == 8, "the handles")
        _not_blank(page, tmp_path / "shape.png", "studio-shape.png")
        # drag the handle nearest the camera along its x arrow
        camera = _camera(view)
        assembly = state.assembly
        shared = {int(v) for n, index in assembly.cage.index.items()
                  if assembly.placed[n].name != "t12" for v in index}  # fmt: skip
        own = [v for v in view.shape.handles if v not in shared]  # the tip's own corners
        vertex = min(own, key=lambda v: np.linalg.norm(
            state.shape.points[v] * SCALE - camera.position))  # fmt: skip
        start = state.shape.points[vertex].copy()
        outward = 1.0 if start[0] > state.shape.points[:, 0].mean() else -1.0  # from the others
        grip, along = _grab(page, view, vertex, tmp_path)
        for step in range(1, 7):
            page.mouse.move(*(grip + 2.0 * step * along), steps=2)
        page.mouse.up()
        _wait(lambda: outward * (state.shape.points[vertex][0] - start[0]) > 1.0
              and view.shape.dragging is None, "the handle's drag")  # fmt: skip
        _wait(lambda: "shape move" in view.message.content, "the move said")
        saved = _save(page, path)
        assert "t12" in saved["shape"]["cage"], "the dragged cage is in the file"
        # toggle a sensing stitch: one on the shown cover, facing the camera
        page.get_by_role("tab", name="Touch").click()
        page.get_by_text(re.compile(r"cover \*?\*?finger1")).first.wait_for(timeout=SLOW * 1000)
        _not_blank(page, tmp_path / "touch.png", "studio-touch.png")
        knit, _ = view.touch.shown
        asked = set(knit.record.sensing)
        eye = _camera(view).position / SCALE
        plain = [s for s in knit.mesh.stitches if s.side == "palmar" and s.kind == "knit"
                 and (s.course, s.needle) not in asked]  # fmt: skip
        plain.sort(
            key=lambda s: -np.dot(s.normal, eye - s.position) / np.linalg.norm(eye - s.position)
        )  # the most squarely seen first
        lifted = np.array([s.position + 0.6 * s.normal for s in plain])
        page.mouse.click(*_on_screen(view, _visible(view, lifted, "cover")))
        page.get_by_text(re.compile("toggled course")).wait_for(timeout=SLOW * 1000)
        saved = _save(page, path)
        sensing = {tuple(s) for s in saved["sensors"]["covers"][0]["sensing"]}
        assert sensing - asked, "the clicked stitch is a sensing point in the file"
        page.get_by_role("button", name="Undo").click()
        page.get_by_text(re.compile("undid toggle")).wait_for(timeout=SLOW * 1000)
        saved = _save(page, path)
        assert {tuple(s) for s in saved["sensors"]["covers"][0]["sensing"]} == asked
        assert "t12" in saved["shape"]["cage"], "undo took back the toggle, not the drag"
        # export the fabrication package
        page.get_by_role("tab", name="Make").click()
        folder = tmp_path / "package"
        # viser's text inputs carry no label the browser ties to them: find it by its value
        field = page.locator(f'input[value="{view.make.folder.value}"]').element_handle()
        assert field is not None
        field.fill(str(folder))
        field.press("Enter")
        _wait(lambda: view.make.folder.value == str(folder), "the folder typed")
        page.get_by_role("button", name="Export fabrication package").click()
        page.get_by_text(re.compile(f"exported to {re.escape(str(folder))}")).wait_for(
            timeout=480_000
        )
        _not_blank(page, tmp_path / "make.png")
        assert page.get_by_text("every check passed").count() == 1
        assert (folder / "sensor_map.json").exists() and (folder / "bom.csv").exists()
        assert len(list((folder / "knit").glob("*.dat"))) == 8
        # the hand's 7 parts and its motor box: two halves, a strap and a spool per servo
        assert len(list((folder / "parts").glob("*.stl"))) == 7 + 2 + 2 * 6
        import mujoco  # the simulation model, as `handloom build` writes it, loads in MuJoCo

        assert mujoco.MjModel.from_xml_path(str(folder / "sim" / "hand.xml")).nbody > 1


def _click_until(page, at: tuple[float, float], said: str) -> None:
    """Click a place in the page again until it says ``said`` (the scene may be on its way)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    deadline = time.time() + SLOW
    while True:
        page.mouse.click(*at)
        try:
            page.get_by_text(said).first.wait_for(timeout=10_000)
            return
        except PlaywrightTimeout:
            assert time.time() < deadline, f"clicks never made the page say {said}"


def test_the_command_serves_a_new_design_grown_undone_and_saved(browser, tmp_path):
    design = tmp_path / "new.json"
    handloom = Path(sys.executable).parent / "handloom"
    proc = subprocess.Popen(
        [str(handloom), "studio", str(design), "--port", str(free_port())],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    try:
        deadline, url = time.time() + SLOW, None
        while time.time() < deadline and url is None:
            match = re.search(r"Studio on (http://\S+)", proc.stdout.readline())
            url = match.group(1) if match else None
        assert url, "the studio printed its URL"
        page = _open(browser, url)
        _click_until(page, (640, 400), "Selected W0")  # the wrist, in the middle of the view
        _choose_rule(page, "Rp1 at W0", "adds C1", option="side up")
        page.get_by_role("button", name="Apply rule").click()
        page.get_by_text(re.compile("applied Rp1")).wait_for(timeout=SLOW * 1000)
        assert [s["rule"] for s in _save(page, design)["derivation"]] == ["Rp1"]
        page.get_by_role("button", name="Undo").click()
        page.get_by_text(re.compile("undid Rp1")).wait_for(timeout=SLOW * 1000)
        assert _save(page, design)["derivation"] == []
    finally:
        proc.terminate()
        proc.wait(timeout=10)
