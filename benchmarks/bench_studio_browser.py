"""Benchmark the Studio in a real browser (headless Debian chromium, software WebGL); prints JSON.

Click → picture: the time from a click (or key) in the page to the first frame the browser
draws that differs from the frame before it, p50 and p95 in ms, on the largest paper hand (the
water bottle with its last finger rule still to apply):

* floor: a small orbit of the camera (the browser redraws the unchanged scene, the server
  is not asked), the time this browser needs to draw one new frame of this hand;
* apply: *Apply rule* on the previewed finger rule (then undone, not timed);
* slider: a click on the lengthen slider's track (alternating between two places);
* stitch: a click on a stitch of the shown cover (toggled on, then off);
* number box (where the Studio has one): a value typed in lengthen's box and Enter.

Frames are read in the page: after each of the page's animation frames the WebGL canvas is
drawn small onto a 2D canvas and hashed; a frame "differs" when its hash does. In the same run,
how many frames changed during 3 s with nothing happening (none is the aim).

    PYTHONPATH=src .venv/bin/python benchmarks/bench_studio_browser.py [--events N]

A click whose picture never changed within 30 s is counted apart (``no_change``).
"""

from __future__ import annotations

import argparse
import json
import socket
import statistics
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from handloom.design_file import load_design
from handloom.grammar.derivation import derive
from handloom.grammar.design import with_locks
from handloom.studio.scene import SCALE
from handloom.studio.server import Studio
from handloom.studio.state import Snapshot, StudioState

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
]  # fmt: skip
VIEW: Any = {"width": 1280, "height": 800}

# After every animation frame, the canvas drawn small and hashed; each change is time-stamped.
WATCH = """() => {
  const gl = [...document.querySelectorAll('canvas')].find(c => c.width > 300);
  const small = document.createElement('canvas'); small.width = 128; small.height = 80;
  const ctx = small.getContext('2d', {willReadFrequently: true});
  window.__frames = {last: null, changes: []};
  const tick = () => {
    ctx.drawImage(gl, 0, 0, 128, 80);
    const d = ctx.getImageData(0, 0, 128, 80).data;
    let h = 0;
    for (let i = 0; i < d.length; i += 1) h = (h * 31 + d[i]) | 0;
    if (h !== window.__frames.last) {
      window.__frames.last = h; window.__frames.changes.push(performance.now());
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _percentiles(times: list[float | None]) -> dict[str, Any]:
    ms = sorted(t for t in times if t is not None)
    out: dict[str, Any] = {"no_change": len(times) - len(ms)}
    if ms:
        out["p50_ms"] = round(statistics.median(ms), 1)
        out["p95_ms"] = round(ms[int(0.95 * len(ms))], 1)
        out["raw_ms"] = [round(m, 1) for m in ms]
    return out


def _wait(condition: Callable[[], bool], what: str, timeout: float = 120.0) -> None:
    deadline = time.time() + timeout
    while not condition():
        if time.time() > deadline:
            raise TimeoutError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _settle(page: Any, quiet: float = 1.5, timeout: float = 60.0) -> None:
    """Wait until no frame has changed for ``quiet`` seconds."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        since = page.evaluate("() => performance.now() - (window.__frames.changes.at(-1) ?? 0)")
        if since > quiet * 1000:
            return
        time.sleep(0.1)


def _click_to_picture(
    page: Any, act: Callable[[], None], hover: Callable[[], None] | None = None,
    timeout: float = 30.0,
) -> tuple[float | None, float | None]:  # fmt: skip
    """ms from ``act`` (a click in the page) to the first changed frame, and to the last one
    before the picture settles (no change for 1.5 s). The pointer is moved to the target
    first (``hover``) and the picture left to settle: viser highlights a clickable mesh under
    the pointer, which is not the click's answer."""
    if hover is not None:
        hover()
    _settle(page)
    start = page.evaluate("() => performance.now()")
    act()
    deadline = time.time() + timeout
    while time.time() < deadline:
        first = page.evaluate(f"() => window.__frames.changes.find(t => t > {start}) ?? null")
        if first is not None:
            _settle(page)
            last = page.evaluate("() => window.__frames.changes.at(-1)")
            return float(first - start), float(last - start)
        time.sleep(0.02)
    return None, None  # the picture never changed (counted apart)


def _both(times: list[tuple[float | None, float | None]]) -> dict[str, Any]:
    return {"first_change": _percentiles([t[0] for t in times]),
            "settled": _percentiles([t[1] for t in times])}  # fmt: skip


def _client(studio: Studio) -> Any:
    _wait(lambda: bool(studio.server.get_clients()), "the tab")
    client = max(studio.server.get_clients().items())[1]
    _wait(lambda: client.camera.image_height > 0, "the tab's camera")
    return client


def _view(studio: Studio) -> Any:
    """The tab's own view of the Studio (its panels and selection), where the Studio has one
    per tab; the Studio itself before."""
    views = getattr(studio, "views", None)
    if views is None:
        return studio
    _wait(lambda: bool(views), "the tab's view")
    return views[max(views)]


def _frame_whole_hand(studio: Studio) -> None:
    """The same view in every version measured: the whole hand, from the palmar side."""
    meshes = studio.cache.meshes(studio.state.assembly, studio.state.shape.points)
    points = np.vstack([m.vertices for m in meshes]) * SCALE
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, size = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
    camera = _client(studio).camera
    camera.look_at = tuple(centre)
    camera.position = tuple(centre + np.array([0.0, -0.35, 0.94]) * 1.2 * size)
    camera.up_direction = (0.0, 1.0, 0.0)
    target = camera.position.copy()
    # the tab reports its camera back: clicks are aimed with the camera it really has
    _wait(lambda: np.allclose(_client(studio).camera.position, target, atol=1e-4), "the view")


def _on_screen(studio: Studio, point_mm: np.ndarray) -> tuple[float, float]:
    import viser.transforms as tf

    camera = _client(studio).camera
    local = tf.SO3(camera.wxyz).as_matrix().T @ (point_mm * SCALE - camera.position)
    focal = (camera.image_height / 2) / np.tan(camera.fov / 2)
    return (float(camera.image_width / 2 + focal * local[0] / local[2]),
            float(camera.image_height / 2 + focal * local[1] / local[2]))  # fmt: skip


def main() -> None:
    from playwright.sync_api import sync_playwright

    parser = argparse.ArgumentParser()
    parser.add_argument("--events", type=int, default=12)
    events = parser.parse_args().events
    design, _ = load_design(EXAMPLES / "water_bottle.json")
    last = design.steps[-2]  # the last finger rule (the final step closes the palm)
    prefix = with_locks(derive(design.grammar, design.steps[:-2]), design.locked)
    studio = Studio(StudioState(Snapshot(prefix)), port=_free_port())
    out: dict[str, Any] = {"hand": "water_bottle", "events": events}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            page = browser.new_page(viewport=VIEW)
            page.goto(studio.url)
            page.wait_for_selector("canvas", timeout=120_000)
            page.get_by_text("handloom Studio").first.wait_for(timeout=120_000)
            _wait(lambda: len(studio.server.get_clients()) > 0, "the tab")
            view = _view(studio)
            page.evaluate(WATCH)
            _frame_whole_hand(studio)
            _settle(page, quiet=3.0, timeout=120)
            grammar = view.grammar

            # floor: orbit the camera a little, left and right
            def orbit(i: int) -> Callable[[], None]:
                def act() -> None:
                    page.mouse.down()
                    page.mouse.move(700 + (6 if i % 2 else -6), 500, steps=1)
                    page.mouse.up()

                return act

            floor = [_click_to_picture(page, orbit(i), partial(page.mouse.move, 700, 500))
                     for i in range(events)]  # fmt: skip
            _frame_whole_hand(studio)

            # idle: frames changed while nothing happens
            _settle(page, quiet=2.0)
            before = page.evaluate("() => window.__frames.changes.length")
            time.sleep(3.0)
            out["idle_frames_changed_in_3s"] = (
                page.evaluate("() => window.__frames.changes.length") - before
            )

            # apply
            view.do(lambda: view.select(last.at))
            apply_button = page.get_by_role("button", name="Apply rule")
            applies = []
            for _ in range(events):
                if hasattr(grammar, "choose"):  # the rules listed in words, options apart
                    view.do(lambda: grammar.choose(last))
                else:  # the Studio before: one entry per application
                    view.do(lambda: setattr(grammar.rule_choice, "value", last.describe()))
                _wait(lambda: bool(grammar.preview_handles), "the preview")
                applies.append(_click_to_picture(page, apply_button.click, apply_button.hover))
                _wait(lambda: "applied" in view.message.content, "the rule")
                view.do(studio.state.undo)
            out["floor"] = _both(floor)
            out["apply"] = _both(applies)

            # slider: lengthen the fingertip by clicking its track
            page.get_by_role("tab", name="Shape").click()
            view.do(lambda: view.select(last.at))
            slider = view.shape.sliders["lengthen"]
            track = page.locator(f'[id="{slider._impl.uuid}"]')
            track.wait_for(timeout=60_000)
            slides = []
            low, high = slider.min, slider.max
            for i in range(events):  # lengthen 1.1, then 1.2: the same values in any layout
                value = 1.2 if i % 2 else 1.1
                at: list[float] = []

                def aim(value: float = value, at: list[float] = at) -> None:
                    box = track.bounding_box()  # now: the panel above may have grown
                    assert box is not None
                    at[:] = [box["x"] + box["width"] * (value - low) / (high - low),
                             box["y"] + box["height"] / 2]  # fmt: skip
                    page.mouse.move(*at)

                def click(at: list[float] = at) -> None:
                    page.mouse.click(*at)

                slides.append(_click_to_picture(page, click, aim))
            out["slider"] = _both(slides)

            # number box, where there is one
            boxes = getattr(view.shape, "boxes", None)
            if boxes is not None:
                # viser ties the box's label to no input: the input in the label's row
                label = page.locator(f'label[for="{boxes["lengthen"]._impl.uuid}"]')
                field = label.locator("xpath=ancestor::*[.//input][1]").locator("input").first
                typed = []
                for i in range(events):
                    text = "1.2" if i % 2 else "1.1"

                    def type_value(text: str = text) -> None:
                        field.fill(text)
                        field.press("Enter")

                    typed.append(_click_to_picture(page, type_value, field.hover))
                out["number_box"] = _both(typed)

            # stitch: on the shown cover, one facing the camera, on and off
            page.get_by_role("tab", name="Touch").click()
            view.do(lambda: studio.state.reopen(EXAMPLES / "water_bottle.json"))  # its covers
            view.do(view.touch.show_cover)
            _wait(lambda: view.touch.shown is not None, "the cover")
            _frame_whole_hand(studio)
            _settle(page)
            knit, mesh = view.touch.shown
            eye = _client(studio).camera.position / SCALE
            facing = [s for s in knit.mesh.stitches if s.kind == "knit"]
            facing.sort(key=lambda s: -float(np.dot(s.normal, eye - s.position)
                                             / np.linalg.norm(eye - s.position)))  # fmt: skip
            target = None
            for stitch in facing[:200]:
                lifted = stitch.position + 0.6 * stitch.normal
                way = lifted - eye
                hit = mesh.ray.intersects_first((eye)[None], (way / np.linalg.norm(way))[None])
                if hit[0] >= 0:
                    target = _on_screen(studio, lifted)
                    break
            assert target is not None, "a stitch in view"
            stitches = []
            for _ in range(events):
                count = len(studio.state.undo_stack)
                stitches.append(
                    _click_to_picture(
                        page, lambda: page.mouse.click(*target), lambda: page.mouse.move(*target)
                    )
                )
                _wait(partial(lambda c: len(studio.state.undo_stack) > c, count), "the toggle")
            out["stitch"] = _both(stitches)
            browser.close()
    finally:
        studio.stop()
    for kind in ("first_change", "settled"):
        floor95 = out["floor"][kind].get("p95_ms")
        out[f"ratios_to_floor_p95_{kind}"] = {
            k: round(out[k][kind]["p95_ms"] / floor95, 2)
            for k in ("apply", "slider", "stitch", "number_box")
            if k in out and "p95_ms" in out[k][kind] and floor95
        }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
