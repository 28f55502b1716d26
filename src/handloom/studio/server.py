"""The Studio in the browser: a viser server over a :class:`StudioState`.

One scene and one panel are shared by every open tab, so all tabs see the same design. The
panel's handlers only call the state's methods, one at a time (viser runs handlers on a thread
pool); the state tells the server what changed and the server sends just the meshes whose
version changed. Errors from refused edits are shown in the panel; the design stays as it was.

Each mode's panel is its own module (``grammar_panel``, ``shape_panel``, ``touch_panel`` and
``make_panel``), written against :class:`~handloom.studio.panel_host.PanelHost`, which this
server's :class:`Studio` is.
"""

from __future__ import annotations

import contextlib
import io
import socket
import threading
import traceback
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from handloom.errors import HandloomError
from handloom.studio.scene import SCALE, ComponentMesh, SceneCache
from handloom.studio.state import StudioError, StudioState, Update

if TYPE_CHECKING:
    import viser

LATER = 0.3  # s: how long a drag pauses before the slow views follow it
PANEL_FREE = 0.5  # of the view's half width, each side of its centre, that the panel leaves


class Studio:
    """The Studio on ``host:port``. Beyond loopback, the page is behind a secret token in its
    address (:attr:`url`) and files are read and written only under ``root`` (the design's
    folder unless given); ``root`` confines them on loopback too when given."""

    def __init__(
        self, state: StudioState, host: str = "127.0.0.1", port: int = 8080,
        root: Path | None = None,
    ) -> None:  # fmt: skip
        import viser

        from handloom.studio.gate import TokenGate, is_loopback, new_token
        from handloom.studio.grammar_panel import GrammarPanel
        from handloom.studio.make_panel import MakePanel
        from handloom.studio.shape_panel import ShapePanel
        from handloom.studio.simulate_panel import SimulatePanel
        from handloom.studio.touch_panel import TouchPanel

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
        self.selected: str | None = None
        self.parts: dict[str, tuple[Any, Hashable]] = {}  # piece name → (scene handle, version)
        self.cache = SceneCache()
        self.timers: dict[str, threading.Timer] = {}
        self.notes: list[str] = []
        self.stopped = False
        self.discard: tuple[object, Path] | None = None  # Open was pressed once over unsaved work
        gui = self.server.gui
        self.status = gui.add_markdown(self._title())
        self.message = gui.add_markdown("Click a green part to grow the hand from it.")
        self._file_folder()
        tabs = gui.add_tab_group()
        with tabs.add_tab("Grammar"):
            self.grammar = GrammarPanel(self)
        with tabs.add_tab("Shape"):
            self.shape = ShapePanel(self)
        with tabs.add_tab("Touch"):
            self.touch = TouchPanel(self)
        with tabs.add_tab("Make"):
            self.make = MakePanel(self)
        with tabs.add_tab("Simulate"):
            self.simulate = SimulatePanel(self)
        self.redraw()
        self._frame_camera()
        self.touch.refresh()
        state.listeners.append(self._on_update)

    @property
    def gui(self) -> viser.GuiApi:
        """Where a panel adds its controls."""
        return self.server.gui

    @property
    def scene(self) -> viser.SceneApi:
        """Where a panel draws in the 3D view."""
        return self.server.scene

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

    def _file_folder(self) -> None:
        gui = self.server.gui
        with gui.add_folder("File"):
            self.path_text = gui.add_text("File", str(self.state.path or "hand.json"))
            gui.add_button("Save").on_click(self.handler(self._save))
            gui.add_button("Open").on_click(self.handler(self._reopen))
            gui.add_button("Undo").on_click(self.handler(self.state.undo))
            gui.add_button("Redo").on_click(self.handler(self.state.redo))

    def _title(self) -> str:
        design = self.state.current.design
        where = self.state.path or "unsaved"
        state = "complete" if design.complete else f"{len(design.open_symbols())} open"
        mark = " (unsaved changes)" if self.state.dirty else ""
        return f"**handloom Studio** · `{where}`{mark} · {len(design.nodes)} parts, {state}"

    def do(self, action: Callable[[], Any], locked: bool = True) -> bool:
        """Run one panel action (holding the Studio's lock, unless the action takes it only
        where it needs it); a refusal is shown, not raised. True if it went through."""
        with self.lock if locked else contextlib.nullcontext():
            self.notes = []
            try:
                result = action()
            except HandloomError as error:
                self.message.content = f"**Refused:** {error}"
                return False
            except Exception as error:  # a handler must not fail where nobody sees it
                traceback.print_exc()
                self.message.content = f"**Failed:** {type(error).__name__}: {error}"
                return False
        with self.lock:
            if isinstance(result, Update):
                self.message.content = result.what
            if self.notes:  # what the views could not follow
                self.message.content += "".join(f"\n\n**Note:** {note}" for note in self.notes)
            self.status.content = self._title()
        return True

    def note(self, text: str) -> None:
        """Say something with the outcome of the action under way (a view that could not
        follow an edit that went through)."""
        self.notes.append(text)

    def handler(self, action: Callable[[], Any], locked: bool = True) -> Callable[[Any], None]:
        """A viser callback that runs ``action`` as :meth:`do` runs it."""

        def handle(_event: Any) -> None:
            self.do(action, locked)

        return handle

    def later(self, key: str, action: Callable[[], Any], delay: float = LATER) -> None:
        """Run ``action`` once no call with the same ``key`` has come for ``delay`` seconds:
        slow redraws (a preview, a cover) wait for a drag to pause instead of lagging it."""
        with self.lock:
            waiting = self.timers.pop(key, None)
            if waiting is not None:
                waiting.cancel()
            timer = threading.Timer(delay, lambda: self.stopped or self.do(action))
            timer.daemon = True
            self.timers[key] = timer
            timer.start()

    def _save(self) -> Update:
        target = self.confined(self.path_text.value, "file")
        pending = self.discard[1] if self.discard is not None else None
        if pending is not None and target == pending and self.state.path is not None:
            # "Save it first": the design goes to its own file, not over the one to open
            self.state.save(self.state.path)
            return Update(f"saved {self.state.path}; press Open to open {pending}")
        self.state.save(target)
        return Update(f"saved {self.state.path}")

    def _reopen(self) -> Update:
        """Open the named file; with unsaved changes, only when asked twice."""
        path = self.confined(self.path_text.value, "file")
        if self.state.dirty and self.discard != (self.state.current, path):
            self.discard = (self.state.current, path)
            keep = (
                f"press Save to save it to {self.state.path} first" if self.state.path
                else "to keep it, type a new name in File and Save it first"
            )  # fmt: skip
            raise StudioError(
                f"this design has unsaved changes: {keep}, or press Open again to discard "
                f"them and open {path}"
            )
        self.discard = None
        try:
            return self.state.reopen(path)
        except HandloomError:
            self.path_text.value = str(self.state.path or "hand.json")  # type: ignore[misc]
            raise

    # -- selection ----------------------------------------------------------------------------

    def select(self, node: str | None) -> None:
        """Select a part (by node name) in every mode: its rules, its cage, its cover start."""
        self.selected = node
        self.state.finish_live_edit()
        self.grammar.selected(node)
        self.shape.selected(node)
        if node is not None:
            self.message.content = f"Selected {node}: {self.grammar.selected_text.content}"

    def _click_handler(self, node: str) -> Callable[[Any], None]:
        return self.handler(lambda: self.select(node))

    # -- scene --------------------------------------------------------------------------------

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
            handle = self.add_mesh(f"/hand/{mesh.node.replace(' ', '_')}", mesh)
            handle.on_click(self._click_handler(mesh.node.split()[0]))
            self.parts[mesh.node] = (handle, mesh.version)

    def add_mesh(self, name: str, mesh: ComponentMesh, opacity: float | None = None) -> Any:
        return self.server.scene.add_mesh_simple(
            name,
            mesh.vertices.astype(np.float32),
            mesh.faces.astype(np.uint32),
            color=mesh.colour,
            scale=SCALE,
            opacity=opacity,
        )

    def _hand_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The hand's bounds (m): its cage, which holds every part."""
        points = self.state.shape.points * SCALE
        return points.min(axis=0), points.max(axis=0)

    def framing(self, direction: np.ndarray, fov: float, aspect: float = 1.6) -> tuple[
        np.ndarray, np.ndarray
    ]:  # fmt: skip
        """Where a camera looking along ``-direction`` with the vertical field of view
        ``fov`` (radians) sees the whole hand, with a margin: (look at, position)."""
        lo, hi = self._hand_box()
        centre, radius = (lo + hi) / 2, 0.5 * float(np.linalg.norm(hi - lo)) + 0.005
        # the panel covers the right quarter of the page: fit the narrower of the two angles
        half = min(fov / 2, np.arctan(np.tan(fov / 2) * aspect * PANEL_FREE))
        distance = 1.1 * radius / np.sin(half)
        direction = direction / np.linalg.norm(direction)
        return centre, centre + direction * distance

    def _frame_camera(self, tabs: bool = False) -> None:
        """Every new tab, and Reset View, look at the whole hand from the palmar side and below;
        with ``tabs``, each open tab whose view no longer holds the hand is framed anew, from
        the side it looks from."""
        camera = self.server.initial_camera
        look_at, position = self.framing(np.array([0.0, -0.35, 0.94]), float(camera.fov))
        camera.position = tuple(position)
        camera.look_at = tuple(look_at)
        camera.up = (0.0, 1.0, 0.0)
        if not tabs:
            return
        for client in list(self.server.get_clients().values()):
            seen = client.camera
            if seen.image_height <= 0 or self._holds_hand(seen):
                continue
            direction = np.asarray(seen.position) - np.asarray(seen.look_at)
            aspect = seen.image_width / seen.image_height
            look_at, position = self.framing(direction, float(seen.fov), aspect)
            with client.atomic():  # the position moves the look-at point with it: first
                seen.position = tuple(position)
                seen.look_at = tuple(look_at)

    def _holds_hand(self, camera: Any) -> bool:
        """Whether every corner of the hand's bounds is in a tab's view (with a margin)."""
        import viser.transforms as tf

        lo, hi = self._hand_box()
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])  # fmt: skip
        local = (corners - np.asarray(camera.position)) @ tf.SO3(camera.wxyz).as_matrix()
        if (local[:, 2] <= 0).any():
            return False
        half_y = np.tan(camera.fov / 2) * 0.95
        half_x = np.tan(camera.fov / 2) * camera.image_width / camera.image_height * PANEL_FREE
        return bool((np.abs(local[:, 0] / local[:, 2]) < half_x).all()
                    and (np.abs(local[:, 1] / local[:, 2]) < half_y).all())  # fmt: skip

    def _on_update(self, update: Update) -> None:
        if update.all:
            self.redraw()  # only meshes whose version changed are sent
        elif update.nodes:
            self.redraw(update.nodes)  # a rule or a shape edit: just the parts it touched
        if update.all or (update.nodes and not update.shape):  # the hand grew or shrank
            self._frame_camera(tabs=True)
        if self.selected is not None:  # a rule may relabel it, an undo may take it away
            node = self.state.current.design.node_now(self.selected)
            self.selected = node.name if node is not None else None
        try:
            self.grammar.updated(update)
            if update.all or update.nodes or update.shape:  # not a save: sliders stay put
                self.shape.selected(self.selected, keep_live=True)  # joints settle: handles follow
            self.touch.updated(update)
        except HandloomError as error:  # the edit went through: a view could not follow it
            self.note(str(error))

    def stop(self) -> None:
        with self.lock:
            self.stopped = True
        self.simulate.stop()
        for timer in self.timers.values():
            timer.cancel()
        if self.gate is not None:
            self.gate.stop()
        self.server.stop()
