"""One browser tab's view of the Studio's document: its own panels (built on the tab's GUI), its
own selection (the cage and handles drawn in the tab's own scene), its own mode, cover shown and
camera, and the file box and messages of what was done from it.

The document (the :class:`~handloom.studio.state.StudioState`, the hand's meshes in the scene
every tab shares, the lock that lets one edit through at a time, undo) is the Studio's; a view
is the :class:`~handloom.studio.panel_host.PanelHost` its panels are written against. The Studio
tells every view of each change, so an edit made in one tab shows in all of them.
"""

from __future__ import annotations

import contextlib
import threading
import traceback
from collections.abc import Callable, Hashable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

from handloom.errors import HandloomError
from handloom.studio.camera import reframe
from handloom.studio.grammar_panel import GrammarPanel
from handloom.studio.make_panel import MakePanel
from handloom.studio.panel_host import PanelHost, send_mesh
from handloom.studio.scene import ComponentMesh, SceneCache
from handloom.studio.shape_panel import ShapePanel
from handloom.studio.simulate_panel import SimulatePanel
from handloom.studio.state import StudioError, StudioState, Update
from handloom.studio.touch_panel import TouchPanel

if TYPE_CHECKING:
    import viser

LATER = 0.3  # s: how long a drag pauses before the slow views follow it
HOW_TO_START = "Click a green part to grow the hand from it."
ELSEWHERE = "In another tab: "
PanelKind = TypeVar("PanelKind")
PanelMaker = Callable[[PanelHost], object]  # a panel class: built with its host, the view


class Document(Protocol):
    """What a view is given by the Studio that holds the document (see ``server.Studio``)."""

    state: StudioState
    server: viser.ViserServer
    lock: threading.RLock
    parts: dict[str, tuple[Any, Hashable]]
    cache: SceneCache
    root: Path | None
    stopped: bool

    def confined(self, text: str, what: str) -> Path: ...

    def title(self) -> str: ...


class TabView:
    """One tab's panels (``panels``: one per (title, panel class) given, in that order) and its
    selection, on ``gui`` and ``scene`` (the tab's own, ``client``'s; without a client, the
    server's, for scripts and tests that drive the Studio without a browser)."""

    def __init__(
        self, studio: Document, gui: viser.GuiApi, scene: viser.SceneApi,
        client: viser.ClientHandle | None, panels: Sequence[tuple[str, PanelMaker]],
    ) -> None:  # fmt: skip
        self.studio = studio
        self.state, self.server, self.lock = studio.state, studio.server, studio.lock
        self.parts, self.cache, self.root = studio.parts, studio.cache, studio.root
        self.client = client
        self._gui, self._scene = gui, scene
        self.selected: str | None = None
        self.timers: dict[str, threading.Timer] = {}
        self.notes: list[str] = []
        self.acting = False  # set while an action from this tab runs
        self.closed = False  # the tab went away
        self.discard: tuple[object, Path] | None = None  # Open was pressed once over unsaved work
        with self.lock:
            self.status = gui.add_markdown(studio.title())
            self.message = gui.add_markdown(HOW_TO_START)
            self._file_folder()
            tabs = gui.add_tab_group()
            self.panels: dict[str, object] = {}
            for title, make in panels:
                with tabs.add_tab(title):
                    self.panels[title] = make(self)
            self.touch.refresh()

    # -- the panels -----------------------------------------------------------------------------

    def panel(self, kind: type[PanelKind]) -> PanelKind:
        """This tab's panel of a kind."""
        return next(p for p in self.panels.values() if isinstance(p, kind))

    @property
    def grammar(self) -> GrammarPanel:
        return self.panel(GrammarPanel)

    @property
    def shape(self) -> ShapePanel:
        return self.panel(ShapePanel)

    @property
    def touch(self) -> TouchPanel:
        return self.panel(TouchPanel)

    @property
    def make(self) -> MakePanel:
        return self.panel(MakePanel)

    @property
    def simulate(self) -> SimulatePanel:
        return self.panel(SimulatePanel)

    @property
    def gui(self) -> viser.GuiApi:
        """Where a panel adds its controls: this tab's GUI."""
        return self._gui

    @property
    def scene(self) -> viser.SceneApi:
        """Where a panel draws what only this tab sees (a preview, a cage, a cover)."""
        return self._scene

    def add_mesh(self, name: str, mesh: ComponentMesh, opacity: float | None = None) -> Any:
        return send_mesh(self._scene, name, mesh, opacity)

    def confined(self, text: str, what: str) -> Path:
        return self.studio.confined(text, what)

    # -- running actions ------------------------------------------------------------------------

    def do(self, action: Callable[[], Any], locked: bool = True) -> bool:
        """Run one panel action (holding the Studio's lock, unless the action takes it only
        where it needs it); a refusal is shown in this tab, not raised. True if it went
        through."""
        with self.lock if locked else contextlib.nullcontext():
            self.notes = []
            self.acting = True
            try:
                result = action()
            except HandloomError as error:
                self.message.content = f"**Refused:** {error}"
                return False
            except Exception as error:  # a handler must not fail where nobody sees it
                traceback.print_exc()
                self.message.content = f"**Failed:** {type(error).__name__}: {error}"
                return False
            finally:
                self.acting = False
        with self.lock:
            if isinstance(result, Update):
                self.message.content = result.what
            if self.notes:  # what the views could not follow
                self.message.content += "".join(f"\n\n**Note:** {note}" for note in self.notes)
            self.status.content = self.studio.title()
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

            def run() -> None:
                if not (self.closed or self.studio.stopped):
                    self.do(action)

            timer = threading.Timer(delay, run)
            timer.daemon = True
            self.timers[key] = timer
            timer.start()

    def close(self) -> None:
        """The tab went away: nothing waits to redraw it."""
        with self.lock:
            self.closed = True
            for timer in self.timers.values():
                timer.cancel()
        for panel in self.panels.values():  # a trial running for this tab stops with it
            stop = getattr(panel, "stop", None)
            if stop is not None:
                stop()

    # -- the file box ---------------------------------------------------------------------------

    def _file_folder(self) -> None:
        gui = self._gui
        with gui.add_folder("File"):
            self.path_text = gui.add_text("File", str(self.state.path or "hand.json"))
            gui.add_button("Save").on_click(self.handler(self._save))
            gui.add_button("Open").on_click(self.handler(self._reopen))
            gui.add_button("Undo").on_click(self.handler(self.state.undo))
            gui.add_button("Redo").on_click(self.handler(self.state.redo))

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

    # -- selection ------------------------------------------------------------------------------

    def select(self, node: str | None) -> None:
        """Select a part (by node name) in this tab, in every mode: its rules, its cage, its
        cover start. Other tabs keep their own selection."""
        self.selected = node
        self.state.finish_live_edit()
        for panel in self.panels.values():
            hook = getattr(panel, "selected", None)
            if hook is not None:
                hook(node)
        if node is not None:
            self.message.content = f"Selected {node}: {self.grammar.selected_text.content}"

    # -- following the document -----------------------------------------------------------------

    def updated(self, update: Update, grew: bool, by: TabView | None) -> None:
        """Follow a change of the document (made from this tab, from another, or ``by`` none:
        a script): the selection (a rule may relabel it, an undo take it away), every panel,
        the camera after the hand ``grew`` or shrank, and the title."""
        if self.closed:
            return
        elsewhere = by is not self
        if elsewhere:
            self.notes = []
        if self.selected is not None:
            node = self.state.current.design.node_now(self.selected)
            self.selected = node.name if node is not None else None
        try:
            for panel in self.panels.values():
                hook = getattr(panel, "updated", None)
                if hook is not None:
                    hook(update)
        except HandloomError as error:  # the edit went through: a view could not follow it
            self.note(str(error))
        if grew and self.client is not None:
            reframe(self.state.shape.points, self.client)
        self.status.content = self.studio.title()
        if elsewhere:  # said here too, so that every tab knows what changed
            notes = "".join(f"\n\n**Note:** {note}" for note in self.notes)
            where = ELSEWHERE if by is not None else ""
            self.message.content = f"{where}{update.what}{notes}"
