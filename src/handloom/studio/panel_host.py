"""What a mode's panel is given by the tab that holds it (``tab_view.TabView``): the document, the
viser server, the tab's own GUI, scene and selection, and the ways to run an action. Panels are
written against this protocol, so they import nothing from the view or the server that build them.

A panel is a class built with its host (``Panel(host)``) that adds its controls to ``host.gui``.
It may have two hooks, which the view calls on every panel that has them, in the panels' order:
``selected(node)`` when the tab selects a part (or ``None``), and ``updated(update)`` after
every change of the document (from any tab) with the :class:`~handloom.studio.state.Update`
that says what changed. The panels are listed once, in ``server.PANELS``."""

from __future__ import annotations

import threading
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from handloom.studio.scene import SCALE, ComponentMesh, SceneCache
from handloom.studio.state import StudioState

if TYPE_CHECKING:
    import viser


class PanelHost(Protocol):
    state: StudioState  # the document, shared by every tab
    server: viser.ViserServer
    lock: threading.RLock  # one edit at a time, whichever tab it comes from
    selected: str | None  # this tab's selection
    parts: dict[str, tuple[Any, Hashable]]  # the hand as drawn for all: name → (handle, version)
    cache: SceneCache
    root: Path | None  # files are read and written only under it, when set
    client: viser.ClientHandle | None  # the tab (None: driven without a browser)

    @property
    def gui(self) -> viser.GuiApi:
        """Where a panel adds its controls (viser's GUI API)."""
        ...

    @property
    def scene(self) -> viser.SceneApi:
        """Where a panel draws in this tab's 3D view (viser's scene API): what only this tab
        sees, beside the hand every tab sees."""
        ...

    def do(self, action: Callable[[], Any], locked: bool = True) -> bool:
        """Run one action as a panel's handler does; a refusal is shown, not raised."""
        ...

    def handler(self, action: Callable[[], Any], locked: bool = True) -> Callable[[Any], None]:
        """A viser callback that runs ``action`` as :meth:`do` runs it."""
        ...

    def later(self, key: str, action: Callable[[], Any], delay: float = ...) -> None:
        """Run ``action`` once no call with the same ``key`` has come for ``delay`` seconds."""
        ...

    def note(self, text: str) -> None:
        """Say something with the outcome of the action under way."""
        ...

    def select(self, node: str | None) -> None: ...

    def confined(self, text: str, what: str) -> Path:
        """A typed path as the Studio uses it: refused if it leads outside the root."""
        ...

    def add_mesh(self, name: str, mesh: ComponentMesh, opacity: float | None = None) -> Any: ...


def send_mesh(
    scene: viser.SceneApi, name: str, mesh: ComponentMesh, opacity: float | None = None
) -> Any:
    """Draw a component piece (mm) in a viser scene (m)."""
    return scene.add_mesh_simple(
        name,
        mesh.vertices.astype(np.float32),
        mesh.faces.astype(np.uint32),
        color=mesh.colour,
        scale=SCALE,
        opacity=opacity,
    )


def panel_svg(svg: str, css_class: str, extra_css: str = "", onclick: str = "") -> str:
    """An SVG drawing as panel HTML at its own size (labels stay readable), in a box that
    scrolls both ways when the drawing is bigger than the panel; ``onclick``: script run in
    the page on a click in it (no double quotes)."""
    assert '"' not in onclick, "the script goes in a double-quoted attribute"
    style = f"<style>{extra_css}</style>" if extra_css else ""
    handler = f' onclick="{onclick}"' if onclick else ""
    return (
        f'{style}<div class="{css_class}"{handler} style="overflow:auto; max-height:45vh; '
        f'border:1px solid #dddddd; border-radius:4px">{svg}</div>'
    )
