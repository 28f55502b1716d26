"""What a mode's panel is given by the Studio that holds it: the document, the viser server, the
shared selection, and the ways to run an action. Panels are written against this protocol, so they
import nothing from the server that builds them (the server imports the panels)."""

from __future__ import annotations

import threading
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from handloom.studio.scene import ComponentMesh, SceneCache
from handloom.studio.state import StudioState

if TYPE_CHECKING:
    import viser


class PanelHost(Protocol):
    state: StudioState
    server: viser.ViserServer
    lock: threading.RLock
    selected: str | None
    parts: dict[str, tuple[Any, Hashable]]  # piece name → (scene handle, version)
    cache: SceneCache
    root: Path | None  # files are read and written only under it, when set

    @property
    def gui(self) -> viser.GuiApi:
        """Where a panel adds its controls (viser's GUI API)."""
        ...

    @property
    def scene(self) -> viser.SceneApi:
        """Where a panel draws in the 3D view (viser's scene API)."""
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


def panel_svg(svg: str, css_class: str, extra_css: str = "") -> str:
    """An SVG drawing as panel HTML at its own size (labels stay readable), in a box that
    scrolls both ways when the drawing is bigger than the panel."""
    style = f"<style>{extra_css}</style>" if extra_css else ""
    return (
        f'{style}<div class="{css_class}" style="overflow:auto; max-height:45vh; '
        f'border:1px solid #dddddd; border-radius:4px">{svg}</div>'
    )
