"""The Studio's fixes for a designer, in a real browser (Playwright driving Debian's chromium):
the secret link beyond loopback, typed values that never lose work, a drag that is one edit,
handles only when asked for. Waits are on conditions (the machine is shared), never fixed."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from handloom.studio.scene import SCALE
from studio_helpers import free_port
from test_studio_browser import (
    CHROMIUM,
    SLOW,
    _camera,
    _click_part,
    _grab,
    _newest,
    _on_screen,
    _open,
    _save,
    _studio,
    _wait,
    browser,  # noqa: F401  (the fixture)
)

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)"
)


def test_beyond_loopback_a_browser_without_the_link_gets_nothing(browser, tmp_path):  # noqa: F811
    design = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", design)
    handloom = Path(sys.executable).parent / "handloom"
    port = free_port()
    proc = subprocess.Popen(
        [str(handloom), "studio", str(design), "--host", "0.0.0.0", "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    try:
        deadline, url, said = time.time() + SLOW, None, []
        while time.time() < deadline and not (url and any("warning" in s for s in said)):
            said.append(proc.stdout.readline())
            match = re.search(r"Studio on (http://\S+)", said[-1])
            url = url or (match.group(1) if match else None)
        assert url, "the studio printed its URL"
        printed = " ".join(said)
        assert "anyone who has the link" in printed and str(tmp_path) in printed, printed
        token = url.rstrip("/").rsplit("/", 1)[-1]
        local = f"http://127.0.0.1:{port}"
        page = browser.new_page()
        for path in ("/", "/index.html", f"/{token[:-2]}/"):
            answer = page.goto(local + path)
            assert answer is not None and answer.status == 403, path
            assert page.locator("canvas").count() == 0
            assert "needs the link" in page.content()
        page.close()
        page = _open(browser, f"{local}/{token}/")  # the link printed: the Studio, working
        page.get_by_text(re.compile(r"\d+ parts, complete")).first.wait_for(timeout=SLOW * 1000)
        page.get_by_role("button", name="Undo").click()
        page.get_by_text("nothing to undo").wait_for(timeout=SLOW * 1000)
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def _box(page, view, op: str):
    """The box for a typed value under ``op``'s slider (viser ties its label to no input:
    the input in the label's row)."""
    label = page.locator(f'label[for="{view.shape.boxes[op]._impl.uuid}"]')
    return label.locator("xpath=ancestor::*[.//input][1]").locator("input").first


def _lengthen_edits(path: Path) -> list[float]:
    record = json.loads(path.read_text())
    return [e["by"] for e in record["shape"]["edits"] if e["op"] == "lengthen"]


def test_a_typed_value_applies_on_enter_and_a_bad_one_keeps_the_last_good(browser, tmp_path):  # noqa: F811
    path = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", path)
    with _studio(path) as studio:
        page = _open(browser, studio.url, studio)
        view = _newest(studio)
        page.get_by_role("tab", name="Shape").click()
        _click_part(page, view, "t16")
        slider = page.locator(f'[id="{view.shape.sliders["lengthen"]._impl.uuid}"]')
        slider.wait_for(timeout=SLOW * 1000)
        # viser's own box beside the slider (one value per keystroke) is not shown
        beside = slider.locator("xpath=following-sibling::*[1]")
        assert beside.count() == 0 or not beside.is_visible()
        box = _box(page, view, "lengthen")
        box.fill("0.92")
        box.press("Enter")
        page.get_by_text(re.compile("shape lengthen")).first.wait_for(timeout=SLOW * 1000)
        assert _save(page, path) and _lengthen_edits(path)[-1] == 0.92
        box.select_text()  # the first keystroke replaces the 0.92
        box.press_sequentially("100", delay=50)  # each keystroke reaches the server
        # on a loaded machine the keystrokes may still be on their way: Enter once they came (none
        # is applied before it, however late they arrive)
        _wait(lambda: view.shape.boxes["lengthen"].value == "100" or "100 is outside"
              in view.message.content, "the typed 100 at the server")  # fmt: skip
        box.press("Enter")
        refusal = "100 is outside that; the shape keeps lengthen 0.92"
        try:
            _wait(lambda: refusal in view.message.content, "the refusal")
        except AssertionError as error:  # what the tab said instead
            raise AssertionError(f"{error}; the tab says: {view.message.content}") from None
        page.get_by_text(re.compile("100 is outside that")).wait_for(timeout=SLOW * 1000)
        _wait(lambda: box.input_value() == "0.92", "the box to show what the shape keeps")
        assert "--by" not in page.content()
        assert _save(page, path) and _lengthen_edits(path)[-1] == 0.92, "the 0.92 is kept"


def test_a_drag_is_one_edit_and_a_refusal_shows_while_the_handle_is_held(browser, tmp_path):  # noqa: F811
    path = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", path)
    with _studio(path) as studio:
        page = _open(browser, studio.url, studio)
        view = _newest(studio)
        state = studio.state
        page.get_by_role("tab", name="Shape").click()
        _click_part(page, view, "t12")
        assert not view.shape.handles, "no handles until asked for"
        page.get_by_text("Show the cage's handles").click()
        _wait(lambda: len(view.shape.handles) == 8, "the handles")
        camera = _camera(view)
        assembly = state.assembly
        shared = {int(v) for n, index in assembly.cage.index.items()
                  if assembly.placed[n].name != "t12" for v in index}  # fmt: skip
        own = [v for v in view.shape.handles if v not in shared]
        vertex = min(own, key=lambda v: np.linalg.norm(
            state.shape.points[v] * SCALE - camera.position))  # fmt: skip
        start = state.shape.points[vertex].copy()
        outward = 1.0 if start[0] > state.shape.points[:, 0].mean() else -1.0
        steps = len(state.undo_stack)
        grip, along = _grab(page, view, vertex, tmp_path)
        made = 0
        for step in range(1, 40):  # outward, slowly, until the tip would meet its neighbour
            mark = state.current
            page.mouse.move(*(grip + 4.0 * step * along), steps=2)
            _wait(lambda m=mark: state.current is not m or "Refused" in view.message.content,
                  "the pose to be made")  # fmt: skip
            if "Refused" in view.message.content:
                break
            made += 1
            time.sleep(0.4)  # a pause longer than the one that used to end a drag
        # refused while the handle is still held, and said on the page
        page.get_by_text(re.compile("Refused")).first.wait_for(timeout=SLOW * 1000)
        assert "let go" in view.message.content
        assert made >= 2, "poses made before the refusal"
        page.mouse.up()
        _wait(lambda: view.shape.dragging is None, "the drag to end")
        _wait(lambda: state._live is None, "the drag's edit to end")
        assert len(state.undo_stack) == steps + 1, "the whole drag is one step to undo"
        moved = state.shape.points[vertex].copy()
        assert outward * (moved[0] - start[0]) > 1.0
        _wait(lambda: np.allclose(np.array(view.shape.handles[vertex].position) / SCALE,
                                  moved, atol=1e-3), "the handle back at the point")  # fmt: skip
        saved = _save(page, path)
        base = json.loads((ROOT / "examples" / "egg.json").read_text())["shape"]["edits"]
        assert len(saved["shape"]["edits"]) == len(base) + 1, "one move edit in the file"
        assert set(saved["shape"]["cage"]) <= {"t12", "t9", "a8", "a11", "j10", "j7", "f6"}
        page.get_by_role("button", name="Undo").click()
        _wait(lambda: np.allclose(state.shape.points[vertex], start), "the undo")


def _hand_in_view(view) -> bool:
    """Whether every cage point of the hand is inside a tab's picture (left of the panel), as
    the tab's own camera projects it."""
    camera = _camera(view)
    width, height = camera.image_width, camera.image_height
    for point in view.state.shape.points:
        x, y = _on_screen(view, point)
        if not (0 <= x <= 0.78 * width and 0 <= y <= height):
            return False
    return True


def test_the_camera_frames_the_whole_hand_as_it_grows_and_on_reset_view(browser, tmp_path):  # noqa: F811
    from handloom.design_file import load_design, save_design
    from handloom.grammar.derivation import derive

    paper, _ = load_design(ROOT / "examples" / "wing_screw.json")
    path = tmp_path / "growing.json"
    save_design(path, derive(paper.grammar, paper.steps[:1]))
    with _studio(path) as studio:
        page = _open(browser, studio.url, studio)
        view = _newest(studio)
        _wait(lambda: _hand_in_view(view), "the hand in view on open")
        for step in paper.steps[1:8]:  # a finger grows out from the palm
            assert view.do(lambda step=step: studio.state.apply(step)), view.message.content
            _wait(lambda: _hand_in_view(view), f"the hand in view after {step.rule}")
        assert view.client is not None
        view.client.camera.look_at = (1.0, 1.0, 1.0)  # the designer looked away
        _wait(lambda: not _hand_in_view(view), "the view to move away")
        page.locator("svg.tabler-icon-adjustments").locator("xpath=..").click()
        page.get_by_role("button", name="Reset View").click()
        _wait(lambda: _hand_in_view(view), "the whole hand after Reset View")
