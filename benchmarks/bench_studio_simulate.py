"""Benchmark the Studio's Simulate mode in a real browser (headless Debian chromium, software
WebGL) on the egg hand's egg task (seed 0); prints JSON.

* run → picture: ms from the click on *Run* to the first frame the browser draws with the
  simulation in it (a fifth of the view is the task's table), the first time (the design's
  simulation model is computed) and again (the model is kept for the design version; the
  design's parts shown in between, so the picture changes back), and to the first frame after
  that which differs (the hand or its colours moving); and to the first changed frame at all;
* the server's part: s from the Run handler to the trial's first frame posed on the hand;
* playback: while the trial plays at real time (the recording has 11 frames a second), the
  frames a second the server sends and the frames a second the browser draws differently
  (hashed after each animation frame, as ``bench_studio_browser.py`` does).

    PYTHONPATH=src .venv/bin/python benchmarks/bench_studio_simulate.py
"""

from __future__ import annotations

import json
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from bench_studio_browser import CHROMIUM, FLAGS, VIEW, _free_port, _wait
from handloom.studio.server import Studio
from handloom.studio.state import StudioState

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
# After every animation frame, the canvas drawn small: each changed frame's time and how much of
# it is the table's brown (the egg scene's table, lit).
WATCH = """() => {
  const gl = [...document.querySelectorAll('canvas')].find(c => c.width > 300);
  const small = document.createElement('canvas'); small.width = 128; small.height = 80;
  const ctx = small.getContext('2d', {willReadFrequently: true});
  window.__frames = {last: null, changes: []};
  const tick = () => {
    ctx.drawImage(gl, 0, 0, 128, 80);
    const d = ctx.getImageData(0, 0, 128, 80).data;
    let h = 0, brown = 0;
    for (let i = 0; i < d.length; i += 4) {
      h = (((h * 31 + d[i]) * 31 + d[i + 1]) * 31 + d[i + 2]) | 0;
      const r = d[i], g = d[i + 1], b = d[i + 2];
      if (r > g && g > b && r - b > 25 && r - b < 110 && r > 90) brown += 1;
    }
    if (h !== window.__frames.last) {
      window.__frames.last = h;
      window.__frames.changes.push([performance.now(), brown / (128 * 80)]);
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}"""
TABLE = 0.2  # of the view: the simulation is drawn


def _quiet(page: Any, quiet: float = 2.0, timeout: float = 60.0) -> None:
    """Wait until no frame has changed for ``quiet`` seconds."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        since = page.evaluate(
            "() => performance.now() - ((window.__frames.changes.at(-1) ?? [0])[0])"
        )
        if since > quiet * 1000:
            return
        time.sleep(0.1)


def _run_once(page: Any, panel: Any) -> dict[str, Any]:
    _quiet(page)
    start = page.evaluate("() => performance.now()")
    page.get_by_role("button", name="Run").click()
    _wait(lambda: panel.recording is not None and panel.playing, "the trial to start", 120)
    _wait(lambda: not panel.playing, "the playback to end", 300)
    time.sleep(3.0)  # the browser draws what it was sent
    changes = page.evaluate(f"() => window.__frames.changes.filter(c => c[0] > {start})")
    shown = panel.played
    played_s = shown[-1] - shown[0] if len(shown) > 1 else 0.0
    drawn = [k for k, (_, table) in enumerate(changes) if table > TABLE]
    first = changes[drawn[0]][0] if drawn else None
    moved = changes[drawn[0] + 1][0] if drawn and drawn[0] + 1 < len(changes) else None
    # the browser's frames while the server was playing (its clock and the page's differ:
    # the window is the page's, from the first drawn frame on, as long as the play lasted)
    during = [t for t, _ in changes if first is not None and first <= t <= first + played_s * 1000]
    return {
        "run_to_first_changed_frame_ms": round(changes[0][0] - start, 1) if changes else None,
        "run_to_picture_ms": round(first - start, 1) if first is not None else None,
        "run_to_first_moved_frame_ms": round(moved - start, 1) if moved is not None else None,
        "server_run_to_first_frame_s": round(panel.first_frame_s or 0.0, 3),
        "frames_recorded": panel.recording.count() if panel.recording else 0,
        "server_frames_per_s": round(panel.playback_rate(), 2),
        "browser_changed_frames_per_s": round(len(during) / played_s, 2) if played_s else None,
    }


def main() -> None:
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="bench-simulate-"))
    shutil.copy(EXAMPLES / "egg.json", folder / "egg.json")
    studio = Studio(StudioState.open(folder / "egg.json"), port=_free_port())
    out: dict[str, Any] = {"hand": "egg", "task": "egg", "seed": 0}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            page = browser.new_page(viewport=VIEW)
            page.goto(studio.url)
            page.wait_for_selector("canvas", timeout=120_000)
            page.get_by_text("handloom Studio").first.wait_for(timeout=120_000)
            _wait(lambda: len(studio.views) > 0, "the tab's view")
            panel = studio.views[max(studio.views)].simulate  # the tab's own Simulate panel
            page.get_by_role("tab", name="Simulate").click()
            page.evaluate(WATCH)
            out["first_run"] = _run_once(page, panel)  # the model is computed
            time.sleep(1.0)
            panel.show_box.value = False  # type: ignore[misc]  # the design again, to Run anew
            time.sleep(2.0)
            out["second_run"] = _run_once(page, panel)  # the model is kept
            browser.close()
    finally:
        studio.stop()
        shutil.rmtree(folder, ignore_errors=True)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
