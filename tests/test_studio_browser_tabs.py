"""Two browser tabs on one Studio (Playwright driving Debian's chromium): the document is shared,
and each tab has its own selection, mode, cage, graph ring and camera. Waits are on conditions
(the machine is shared), never fixed."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from conftest import ROOT
from test_studio_browser import (
    CHROMIUM,
    SLOW,
    _click_part,
    _newest,
    _open,
    _save,
    _studio,
    _wait,
    browser,  # noqa: F401  (the fixture)
)
from test_studio_browser_fixes import _box

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)"
)


def _ringed(page) -> str:
    """The style that rings the selected part in a tab's design graph (empty: none ringed)."""
    style = page.locator(".handloom-graph").locator("xpath=preceding-sibling::style")
    return " ".join(style.all_text_contents())


def test_two_tabs_select_apart_and_share_every_edit(browser, tmp_path):  # noqa: F811
    path = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", path)
    with _studio(path) as studio:
        first = _open(browser, studio.url, studio)
        one = _newest(studio)
        second = _open(browser, studio.url, studio)
        two = _newest(studio)
        assert one is not two and len(studio.views) == 2, "a view of its own for each tab"
        # each tab selects a part of its own, and keeps it
        _click_part(first, one, "t12")
        _click_part(second, two, "t16")
        assert (one.selected, two.selected) == ("t12", "t16")
        _wait(lambda: 'data-node="t16"' in _ringed(second), "t16 ringed in the second graph")
        assert 'data-node="t12"' in _ringed(first) and "t16" not in _ringed(first)
        assert first.get_by_text("Selected t16").count() == 0, "no word of the other's click"
        # the graph's part list sets the selection too, in its own tab only
        second.get_by_label("Part", exact=True).click()
        second.get_by_role("option", name="j10", exact=True).click()
        second.get_by_text("Selected j10").wait_for(timeout=SLOW * 1000)
        _wait(lambda: 'data-node="j10"' in _ringed(second), "j10 ringed in the second graph")
        assert (one.selected, two.selected) == ("t12", "j10")
        # and so does a click on a part in the graph
        second.locator('.handloom-graph g.node[data-node="a8"]').click()
        second.get_by_text("Selected a8").wait_for(timeout=SLOW * 1000)
        assert (one.selected, two.selected) == ("t12", "a8")
        assert second.get_by_text("Picked in the graph").count() == 0 or not (
            second.get_by_text("Picked in the graph").first.is_visible()
        ), "the box the click writes into is out of sight"
        # a mode chosen in one tab: the other stays where it was
        first.get_by_role("tab", name="Shape").click()
        first.get_by_text("Show the cage's handles").click()
        _wait(lambda: len(one.shape.handles) == 8, "the first tab's handles")
        assert not two.shape.handles, "the second tab asked for no handles"
        assert second.get_by_role("button", name="Apply rule").is_visible()
        assert not second.get_by_text("Show the cage's handles").is_visible()
        assert one.shape.lines is not two.shape.lines, "each tab draws its own cage"
        # an edit in one tab shows in both; each keeps its selection
        box = _box(first, one, "lengthen")
        box.fill("1.1")
        box.press("Enter")
        first.get_by_text(re.compile("shape lengthen")).first.wait_for(timeout=SLOW * 1000)
        second.get_by_text(re.compile("In another tab: shape lengthen")).wait_for(
            timeout=SLOW * 1000
        )
        edits = _save(second, path)["shape"]["edits"]  # saved from the other tab
        assert (edits[-1]["op"], edits[-1]["by"], edits[-1].get("part")) == ("lengthen", 1.1, "t12")
        assert (one.selected, two.selected) == ("t12", "a8")
        # each tab's camera is its own: one turned away, the other stays
        assert one.client is not None and two.client is not None
        kept = np.array(two.client.camera.position)
        one.client.camera.look_at = (1.0, 1.0, 1.0)
        _wait(lambda: np.allclose(one.client.camera.look_at, (1.0, 1.0, 1.0), atol=1e-3),
              "the first tab's camera to turn")  # fmt: skip
        assert np.allclose(two.client.camera.position, kept)
        # undo from the second tab takes back the first tab's edit; then it closes
        second.get_by_role("button", name="Undo").click()
        first.get_by_text(re.compile("In another tab: undid shape lengthen")).wait_for(
            timeout=SLOW * 1000
        )
        second.close()
        _wait(lambda: len(studio.views) == 1, "the closed tab's view to go")
        first.get_by_role("button", name="Redo").click()  # the tab left keeps working
        first.get_by_text(re.compile("^redid shape lengthen")).wait_for(timeout=SLOW * 1000)
        assert one.selected == "t12"
