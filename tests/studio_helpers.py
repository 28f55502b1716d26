"""What the Studio's tests share: a free port, and the Studio served on a copy of the egg hand
(driven through its view without a browser)."""

from __future__ import annotations

import shutil
import socket
from collections.abc import Iterator
from pathlib import Path

from conftest import ROOT
from handloom.studio.server import Studio
from handloom.studio.state import StudioState
from handloom.studio.tab_view import TabView


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def egg_studio(tmp_path: Path) -> Iterator[TabView]:
    """The Studio on loopback, on a copy of the egg hand in ``tmp_path``: its view without a
    browser (a fixture's body)."""
    path = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", path)
    made = Studio(StudioState.open(path), port=free_port())
    try:
        yield made.headless_view()
    finally:
        made.stop()
