"""What the Studio's tests share: a free port, and the Studio served on a copy of the egg hand."""

from __future__ import annotations

import shutil
import socket
from collections.abc import Iterator
from pathlib import Path

from conftest import ROOT
from handloom.studio.server import Studio
from handloom.studio.state import StudioState


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def egg_studio(tmp_path: Path) -> Iterator[Studio]:
    """The Studio on loopback, on a copy of the egg hand in ``tmp_path`` (a fixture's body)."""
    path = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", path)
    made = Studio(StudioState.open(path), port=free_port())
    try:
        yield made
    finally:
        made.stop()
