"""The Studio end to end, in a real browser: Playwright driving Debian's chromium (headless,
software WebGL), as `.ci/run` installs it. Each step is checked in the design file or the files on
disk, and a screenshot of each mode is checked not blank."""

from __future__ import annotations

import json
import re
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
]  # fmt: skip
pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)"
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _studio(design: Path) -> Iterator[str]:
    handloom = Path(sys.executable).parent / "handloom"
    proc = subprocess.Popen(
        [str(handloom), "studio", str(design), "--port", str(_free_port())],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    deadline = time.time() + 60
    url = None
    while time.time() < deadline and url is None:
        line = proc.stdout.readline()
        match = re.search(r"Studio on (http://\S+)", line)
        url = match.group(1) if match else None
    try:
        assert url, "the studio printed its URL"
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@pytest.fixture
def browser_page():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        yield page
        browser.close()


def _open(page, url: str) -> None:
    page.goto(url)
    page.wait_for_selector("canvas", timeout=60_000)
    page.get_by_text("handloom Studio").first.wait_for(timeout=60_000)
    time.sleep(2)  # the scene arrives over the websocket


def _not_blank(page, path: Path) -> None:
    page.screenshot(path=str(path))
    from PIL import Image

    pixels = np.asarray(Image.open(path).convert("L"), dtype=float)
    scene = pixels[200:, 100:900]  # leave out the software-WebGL notice and the panel
    assert scene.std() > 5, f"{path.name} is blank"


def test_grow_a_hand_by_clicking_then_undo_and_save(browser_page, tmp_path):
    page, design = browser_page, tmp_path / "new.json"
    for url in _studio(design):
        _open(page, url)
        _not_blank(page, tmp_path / "grammar.png")
        page.mouse.click(640, 400)  # the wrist, in the middle of the view
        page.get_by_text("Selected W0").wait_for(timeout=20_000)
        page.get_by_label("Rule").click()
        page.get_by_role("option", name=re.compile(r"^Rp1 at W0 side up")).click()
        page.get_by_role("button", name="Apply rule").click()
        page.get_by_text(re.compile("applied Rp1")).wait_for(timeout=20_000)
        page.get_by_role("button", name="Save").click()
        page.get_by_text("saved").first.wait_for(timeout=20_000)
        steps = json.loads(design.read_text())["derivation"]
        assert [s["rule"] for s in steps] == ["Rp1"]
        page.get_by_role("button", name="Undo").click()
        page.get_by_text(re.compile("undid Rp1")).wait_for(timeout=20_000)
        page.get_by_role("button", name="Save").click()
        time.sleep(1)
        assert json.loads(design.read_text())["derivation"] == []


def test_a_paper_hand_in_every_mode_and_exported(browser_page, tmp_path):
    page, design = browser_page, tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", design)
    for url in _studio(design):
        _open(page, url)
        for mode in ("Shape", "Touch"):
            page.get_by_role("tab", name=mode).click()
            time.sleep(1)
            _not_blank(page, tmp_path / f"{mode.lower()}.png")
        page.get_by_text(re.compile(r"cover \*?\*?finger1|6 sensing points")).first.wait_for()
        page.get_by_role("tab", name="Make").click()
        folder = tmp_path / "package"
        # viser's text inputs carry no label the browser ties to them: find it by its value
        field = page.locator('input[value="build/studio"]').element_handle()
        assert field is not None
        field.fill(str(folder))
        field.press("Enter")
        time.sleep(1)
        page.get_by_role("button", name="Export fabrication package").click()
        page.get_by_text(re.compile(f"exported to {re.escape(str(folder))}")).wait_for(
            timeout=180_000
        )
        _not_blank(page, tmp_path / "make.png")
        assert (folder / "sensor_map.json").exists() and (folder / "bom.csv").exists()
        assert len(list((folder / "knit").glob("*.dat"))) == 8
        assert len(list((folder / "parts").glob("*.stl"))) == 7
