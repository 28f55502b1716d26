"""The Studio's Simulate mode in a real browser (Playwright, Debian's chromium, headless): the egg
task runs on the egg hand to its verdict while the hand plays in the page, and the sensing
points' colours, as the browser draws them, are warmer while the egg is held than as the pads
begin to close."""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from handloom.studio.scene import SCALE
from test_studio_browser import (
    CHROMIUM,
    _camera,
    _newest,
    _not_blank,
    _on_screen,
    _open,
    _studio,
    _wait,
    browser,  # noqa: F401  (the fixture)
)

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)"
)
WARM = 0  # red less blue: -140 at rest, 0 at a fifth of the threshold, 200 at half of it
DRAWN = (
    90  # RGB distance: a pixel this near the colour sent is the dot (seen through a part, maybe)
)


def _dots_seen(page, view, path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Screenshot the page; for each sensing point in view, the colour the server sent it and
    the browser's pixel there (both RGB)."""
    from PIL import Image

    panel = view.simulate
    assert panel.view is not None
    _wait(lambda: np.allclose(_camera(view).look_at, panel.view_look_at, atol=1e-3),
          "the tab's camera to look at the simulation")  # fmt: skip
    sent = panel.view.shown_colours().astype(float)
    where = panel.view.sensing_points()
    page.screenshot(path=str(path))
    pixels = np.asarray(Image.open(path).convert("RGB"), dtype=float)
    height, width = pixels.shape[:2]
    seen, wanted = [], []
    for colour, point in zip(sent, where, strict=True):
        u, v = _on_screen(view, point / SCALE)
        if 0 <= u < width * 0.7 and 0 <= v < height:  # the panel covers the right of the page
            seen.append(pixels[int(v), int(u)])
            wanted.append(colour)
    return np.array(wanted), np.array(seen)


def _dots_drawn(page, view, path: Path, need: int = 3, timeout: float = 60.0):
    """:func:`_dots_seen` once the browser has drawn at least ``need`` dots in the colours
    sent (it draws what it was sent a moment later, slower on a loaded machine), or as it was
    when ``timeout`` ran out."""
    deadline = time.time() + timeout
    while True:
        wanted, seen = _dots_seen(page, view, path)
        drawn = np.linalg.norm(seen - wanted, axis=1) < DRAWN if len(wanted) else np.zeros(0)
        if drawn.sum() >= need or time.time() > deadline:
            return wanted, seen
        time.sleep(1.0)


def test_the_egg_task_runs_to_its_verdict_and_the_pressure_colours_change(browser, tmp_path):  # noqa: F811
    design = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", design)
    with _studio(design) as studio:
        page = _open(browser, studio.url, studio)
        view = _newest(studio)
        page.get_by_role("tab", name="Simulate").click()
        page.get_by_role("button", name="Run").click()
        panel = view.simulate
        # played to the end: the verdict and why
        page.get_by_text(re.compile(r"Verdict: success seed 0: picked up, shaken and put back")
                         ).wait_for(timeout=120_000)  # fmt: skip
        _wait(lambda: not panel.playing, "the playback to end")
        recording = panel.recording
        assert recording is not None and panel.shown == recording.count() - 1
        states = [s for _, s in recording.transitions]
        assert states[:5] == ["zero", "approach", "settle", "close", "squeeze"]
        assert states[-1] == "done"
        assert "shake" in states
        page.locator(".uplot").first.scroll_into_view_if_needed()  # the plot and the verdict
        time.sleep(0.5)
        _not_blank(page, tmp_path / "simulate.png", "studio-simulate.png")
        # at the end, the browser has drawn the dots in the colours sent (seen through the
        # see-through parts, so not every dot matches)
        wanted_last, seen_last = _dots_drawn(page, view, tmp_path / "end.png")
        # with the frame slider's keys: back from the last frame (where the playing ended) to
        # the shake, the egg held between the pads, then Home and on to where the pads began
        # to close, when no point feels much yet (each key redraws the scene, a second or two
        # in software WebGL: going from the nearer end spares most keys, both arrows pressed)
        last = recording.count() - 1
        shaken = [k for k in range(recording.count()) if recording.frame(k).state == "shake"]
        closing = next(k for k in range(recording.count()) if recording.frame(k).state == "close")
        thumb = page.locator(f'[role="slider"][aria-valuemax="{last}"]').first
        thumb.focus()
        assert panel.shown == last
        held = shaken[len(shaken) // 2]
        for _ in range(last - held):
            page.keyboard.press("ArrowLeft")
        _wait(lambda: panel.shown == held, "the slider to reach the shake")
        wanted_end, seen_end = _dots_seen(page, view, tmp_path / "held.png")
        page.keyboard.press("Home")
        _wait(lambda: panel.shown == 0, "the slider to go to the first frame")
        for _ in range(closing):
            page.keyboard.press("ArrowRight")
        _wait(lambda: panel.shown == closing, "the slider to reach the closing start")
        assert panel.shown == closing and recording.frame(closing).state == "close"
        assert recording.frame(held).time > recording.frame(panel.shown).time + 2
        deadline = time.time() + 60
        while True:  # the browser redraws the closing start a moment later
            wanted_start, seen_start = _dots_seen(page, view, tmp_path / "closing.png")
            if len(seen_start) != len(seen_end) or time.time() > deadline:
                break
            if not np.array_equal(np.sort(seen_start, axis=0), np.sort(seen_end, axis=0)):
                break
            time.sleep(1.0)
    # the server sent warmer colours while the egg was held than as the pads began to close
    assert len(wanted_start) >= 10 and len(wanted_end) >= 10, "too few sensing points in view"
    warm_start = wanted_start[:, 0] - wanted_start[:, 2]  # red less blue: 0 at rest's blue
    warm_end = wanted_end[:, 0] - wanted_end[:, 2]
    assert (warm_end > WARM).sum() > (warm_start > WARM).sum(), (warm_start, warm_end)
    # and the browser drew them: while held, dots in the colours sent (seen through the
    # see-through parts, so not every dot matches), and back at the closing start it redrew
    # them (which dots show depends on the pose and the parts in front, so no dot-by-dot match)
    drawn_last = np.linalg.norm(seen_last - wanted_last, axis=1) < DRAWN
    assert drawn_last.sum() >= 3, drawn_last.sum()
    assert len(seen_start) >= 10 and (seen_start.std(axis=0) > 0).any()
    assert not np.array_equal(np.sort(seen_start, axis=0), np.sort(seen_end, axis=0))
