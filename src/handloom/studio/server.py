"""The Studio in the browser: a viser server over one :class:`StudioState`, with a view per tab.

The document is one: the state (every edit, undo and redo), the hand's meshes in the scene every
tab shares, and the lock that lets one edit through at a time, whichever tab it comes from. Each
tab that connects gets a :class:`~handloom.studio.tab_view.TabView` of its own: its own panels
(built on the tab's GUI), selection (its cage and handles in the tab's own scene), mode, cover
shown and camera. A tab's handlers only call the state's methods; the state tells the server
what changed, the server sends just the meshes whose version changed and tells every tab's
view, so an edit made in one tab shows in all of them. Errors from refused edits are shown in
the tab they came from; the design stays as it was.

Each mode's panel is its own module (``grammar_panel``, ``shape_panel``, ``touch_panel`` and
``make_panel``), written against :class:`~handloom.studio.panel_host.PanelHost`, which a tab's
view is; :data:`PANELS` lists them, in the order of their tabs.
"""

from __future__ import annotations

import contextlib
import io
import socket
import threading
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from handloom.studio.camera import START_SIDE, framing
from handloom.studio.grammar_panel import GrammarPanel
from handloom.studio.make_panel import MakePanel
from handloom.studio.panel_host import send_mesh
from handloom.studio.scene import SCALE, SceneCache
from handloom.studio.shape_panel import ShapePanel
from handloom.studio.simulate_panel import SimulatePanel
from handloom.studio.state import StudioError, StudioState, Update
from handloom.studio.tab_view import PanelMaker, TabView
from handloom.studio.touch_panel import TouchPanel

if TYPE_CHECKING:
    import viser

__all__ = ["PANELS", "SCALE", "Studio", "TabView"]

# each tab's modes, in order: (title, panel class); a new mode is one more line
PANELS: list[tuple[str, PanelMaker]] = [
    ("Grammar", GrammarPanel),
    ("Shape", ShapePanel),
    ("Touch", TouchPanel),
    ("Make", MakePanel),
    ("Simulate", SimulatePanel),
]


class Studio:
    """The Studio on ``host:port``. Beyond loopback, the page is behind a secret token in its
    address (:attr:`url`) and files are read and written only under ``root`` (the design's
    folder unless given); ``root`` confines them on loopback too when given.

    ``views`` holds the view of each open tab, by viser's client id."""

    def __init__(
        self, state: StudioState, host: str = "127.0.0.1", port: int = 8080,
        root: Path | None = None,
    ) -> None:  # fmt: skip
        import viser

        from handloom.studio.gate import TokenGate, is_loopback, new_token

        self.state = state
        self.host = host
        self.gate: TokenGate | None = None
        self.token: str | None = None
        if not is_loopback(host) and root is None:
            root = state.path.parent if state.path is not None else Path.cwd()
        self.root = root.resolve() if root is not None else None
        if is_loopback(host):
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        else:  # viser on loopback, behind the gate that checks the token
            with contextlib.redirect_stdout(io.StringIO()):  # its banner names the open door
                self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
            self.token = new_token()
            self.gate = TokenGate(host, port, self.server.get_port(), self.token)
        self.lock = threading.RLock()  # one edit at a time, whichever tab it comes from
        self.parts: dict[str, tuple[Any, Hashable]] = {}  # piece name → (scene handle, version)
        self.cache = SceneCache()
        self.stopped = False
        self.views: dict[int, TabView] = {}
        self._headless: TabView | None = None
        with self.lock:
            self.redraw()
            self._frame_new_tabs()
            state.listeners.append(self._on_update)
        self.server.on_client_connect(self._connected)
        self.server.on_client_disconnect(self._disconnected)

    # -- tabs -----------------------------------------------------------------------------------

    def _connected(self, client: viser.ClientHandle) -> None:
        """A tab opened: its own panels and selection (on viser's thread pool)."""
        with self.lock:
            if self.stopped or client.client_id in self.views:
                return
            self.views[client.client_id] = TabView(self, client.gui, client.scene, client, PANELS)

    def _disconnected(self, client: viser.ClientHandle) -> None:
        with self.lock:
            view = self.views.pop(client.client_id, None)
        if view is not None:
            view.close()

    def headless_view(self) -> TabView:
        """A view with no tab behind it, on the server's own GUI and scene (so a tab that
        connects sees it too, beside its own): for scripts, tests and benchmarks that drive
        the panels without a browser. Made once."""
        with self.lock:
            if self._headless is None:
                self._headless = TabView(self, self.server.gui, self.server.scene, None, PANELS)
            return self._headless

    def all_views(self) -> list[TabView]:
        """Every open tab's view (in the order they connected), and the headless one if made."""
        with self.lock:
            views = [self.views[k] for k in sorted(self.views)]
            return views + ([self._headless] if self._headless is not None else [])

    @property
    def url(self) -> str:
        """The address to open: beyond loopback, with the token (nothing is served without)."""
        if self.gate is not None:
            # every address of this machine: name it as other machines reach it
            shown = socket.gethostname() if self.host in ("0.0.0.0", "::", "") else self.host
            shown = f"[{shown}]" if ":" in shown else shown  # an IPv6 address
            return f"http://{shown}:{self.gate.port}/{self.token}/"
        return f"http://{self.host}:{self.server.get_port()}"

    def confined(self, text: str, what: str) -> Path:
        """The path typed in a box, as the Studio will use it: under the root if there is one
        (relative paths are taken from the root), refused if it leads outside."""
        path = Path(text.strip()).expanduser()
        if not text.strip():
            raise StudioError(f"type a {what} path first")
        if self.root is None:
            return path
        full = (self.root / path).resolve()
        if not full.is_relative_to(self.root):
            raise StudioError(
                f"{text.strip()}: outside {self.root}, the only folder this Studio reads and "
                "writes (start it with --root to choose another)"
            )
        return full

    def title(self) -> str:
        """The line at the top of every tab: the file, unsaved changes, the hand's size."""
        design = self.state.current.design
        where = self.state.path or "unsaved"
        state = "complete" if design.complete else f"{len(design.open_symbols())} open"
        mark = " (unsaved changes)" if self.state.dirty else ""
        return f"**handloom Studio** · `{where}`{mark} · {len(design.nodes)} parts, {state}"

    # -- the scene every tab shares -------------------------------------------------------------

    def redraw(self, only: frozenset[str] | None = None) -> None:
        """Send the pieces whose mesh changed: of every component, or of the nodes in ``only``."""
        meshes = self.cache.meshes(self.state.assembly, self.state.shape.points, only)
        present = {mesh.node for mesh in meshes}
        for name in list(self.parts):
            if (only is None or name.split()[0] in only) and name not in present:
                self.parts.pop(name)[0].remove()
        for mesh in meshes:
            drawn = self.parts.get(mesh.node)
            if drawn is not None and drawn[1] == mesh.version:
                continue
            if drawn is not None:
                drawn[0].remove()
            handle = send_mesh(self.server.scene, f"/hand/{mesh.node.replace(' ', '_')}", mesh)
            handle.on_click(self._click_handler(mesh.node.split()[0]))
            self.parts[mesh.node] = (handle, mesh.version)

    def _click_handler(self, node: str) -> Callable[[Any], None]:
        """A click on a part selects it in the tab it came from."""

        def clicked(event: Any) -> None:
            view = self.views.get(getattr(event, "client_id", -1), self._headless)
            if view is not None:
                view.do(lambda: view.select(node))

        return clicked

    def _frame_new_tabs(self) -> None:
        """Every new tab, and Reset View, look at the whole hand from the palmar side and
        below."""
        camera = self.server.initial_camera
        look_at, position = framing(self.state.shape.points, START_SIDE, float(camera.fov))
        camera.position = tuple(position)
        camera.look_at = tuple(look_at)
        camera.up = (0.0, 1.0, 0.0)

    def _on_update(self, update: Update) -> None:
        if update.all:
            self.redraw()  # only meshes whose version changed are sent
        elif update.nodes:
            self.redraw(update.nodes)  # a rule or a shape edit: just the parts it touched
        grew = update.all or bool(update.nodes and not update.shape)  # grew or shrank
        if grew:
            self._frame_new_tabs()
        views = self.all_views()
        by = next((view for view in views if view.acting), None)
        for view in views:  # each tab follows, its own way
            view.updated(update, grew, by)

    def stop(self) -> None:
        with self.lock:
            self.stopped = True
        for view in self.all_views():
            view.close()
        if self.gate is not None:
            self.gate.stop()
        self.server.stop()
