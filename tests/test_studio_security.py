"""The Studio served beyond loopback: nothing is served without the secret token in the address
(neither the page nor the websocket), and files are opened, saved and exported only under the
root; a refused path leaves the file system untouched."""

from __future__ import annotations

import asyncio
import shutil
import socket
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from conftest import ROOT
from handloom.studio.server import Studio
from handloom.studio.state import StudioState
from studio_helpers import free_port


@pytest.fixture
def served(tmp_path):
    """The Studio on every address of this machine, on a copy of the egg hand in ``inside``."""
    inside = tmp_path / "inside"
    inside.mkdir()
    path = inside / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", path)
    made = Studio(StudioState.open(path), host="0.0.0.0", port=free_port())
    try:
        yield made
    finally:
        made.stop()


def _status(url: str) -> tuple[int, bytes]:
    try:
        with urllib.request.urlopen(url, timeout=30) as answer:
            return answer.status, answer.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()


def _websocket(url: str) -> str:
    """How a websocket handshake at ``url`` ends: "refused 403", or the first message's kind."""
    import viser
    from websockets.asyncio.client import connect
    from websockets.exceptions import InvalidStatus
    from websockets.typing import Subprotocol

    async def attempt() -> str:
        try:
            async with connect(url, subprotocols=[Subprotocol(f"viser-v{viser.__version__}")],
                               open_timeout=30, max_size=None) as socket_:  # fmt: skip
                message = await asyncio.wait_for(socket_.recv(), timeout=30)
                return f"open, first message {len(message)} bytes"
        except InvalidStatus as error:
            return f"refused {error.response.status_code}"

    return asyncio.run(attempt())


def test_without_the_token_the_page_and_the_websocket_are_refused(served):
    port = served.gate.port
    assert served.token and served.token in served.url
    for path in ("/", "/index.html", "/wrong-token/", f"/{served.token[:-1]}/",
                 f"/x{served.token}/"):  # fmt: skip
        status, body = _status(f"http://127.0.0.1:{port}{path}")
        assert status == 403, path
        assert b"<html" not in body.lower()
        assert _websocket(f"ws://127.0.0.1:{port}{path.rstrip('/')}") == "refused 403", path
    status, body = _status(f"http://127.0.0.1:{port}/{served.token}/")
    assert status == 200 and b"<html" in body.lower(), "the link printed at start opens it"
    opened = _websocket(f"ws://127.0.0.1:{port}/{served.token}")
    assert opened.startswith("open"), opened
    # viser itself listens on loopback only: the public address is the gate's
    assert served.server.get_port() != port
    with socket.socket() as s:
        assert s.connect_ex(("127.0.0.1", served.server.get_port())) == 0


def test_beyond_loopback_files_stay_in_the_designs_folder(served, tmp_path):
    inside = tmp_path / "inside"
    assert served.root == inside.resolve()
    view = served.headless_view()  # the panels, driven without a browser
    (inside / "link").symlink_to(tmp_path)  # a way out through a link is a way out too
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    for outside in (str(tmp_path / "stolen.json"), "../stolen.json", "link/stolen.json",
                    "/etc/passwd", "~/stolen.json"):  # fmt: skip
        view.path_text.value = outside
        assert not view.do(view._save), outside
        assert "outside" in view.message.content and str(inside.resolve()) in view.message.content
        assert not view.do(view._reopen), outside
        assert "outside" in view.message.content
        view.make.folder.value = outside
        assert not view.do(view.make.export, locked=False), outside
        assert "outside" in view.message.content
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert served.state.path == inside / "egg.json", "the design is still the one opened"
    view.path_text.value = "copy.json"  # a relative path is taken from the root
    assert view.do(view._save), view.message.content
    assert (inside / "copy.json").exists()


def test_a_root_given_on_loopback_confines_files_too(tmp_path):
    inside = tmp_path / "inside"
    inside.mkdir()
    state = StudioState.new()
    made = Studio(state, port=free_port(), root=inside)
    try:
        assert made.token is None, "loopback: no token"
        view = made.headless_view()
        view.path_text.value = str(tmp_path / "out.json")
        assert not view.do(view._save)
        assert not (tmp_path / "out.json").exists()
        assert Path(view.make.folder.value).is_absolute()
        assert Path(view.make.folder.value).parent == inside.resolve()
    finally:
        made.stop()
