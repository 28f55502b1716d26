"""The Studio's Shape mode: the cage of the selected part (or of its whole finger) with a handle
on every control point, and the named edits as sliders that act as they move. Joints settle on
every move; a move the library refuses is undone on screen, with its reason shown.

A slider reads as the edit made since the part was selected: moving it again replaces its
earlier edit, and a handle's drag is one edit too, so each gesture is one step to undo."""

from __future__ import annotations

from typing import Any

import numpy as np

from handloom.shape.control_points import ShapeRefused
from handloom.shape.edits import Edit, finger_nodes
from handloom.studio.panel_host import PanelHost
from handloom.studio.scene import SCALE
from handloom.studio.state import StudioError

# op: (low, high, step, neutral); factors, or mm at the tip for shear and bend
SLIDERS: dict[str, tuple[float, float, float, float]] = {
    "lengthen": (0.5, 2.0, 0.02, 1.0),
    "widen": (0.5, 2.0, 0.02, 1.0),
    "thicken": (0.5, 2.0, 0.02, 1.0),
    "taper": (0.5, 2.0, 0.02, 1.0),
    "shear": (-30.0, 30.0, 0.5, 0.0),
    "bend": (-30.0, 30.0, 0.5, 0.0),
}
PART, FINGER = "the selected part", "its whole finger"


def finger_of(studio: PanelHost, node: str) -> int | None:
    """The finger (numbered by knuckle, as ``handloom shape --finger`` numbers them) that
    holds a component, or None (a palm cell)."""
    assembly = studio.state.assembly
    node_id = assembly.design.node(node).id
    finger = 1
    while True:
        try:
            nodes = finger_nodes(assembly, finger)
        except ShapeRefused:
            return None
        if node_id in nodes:
            return finger
        finger += 1


class ShapePanel:
    def __init__(self, studio: PanelHost) -> None:
        gui = studio.server.gui
        self.studio = studio
        self.handles: dict[int, Any] = {}  # control point → its transform control
        self.lines: Any = None
        self.quiet = False  # set while the panel itself moves a slider
        self.editing = False  # set while a slider's or handle's edit is being made
        self.dragging: int | None = None  # the control point whose handle is being dragged
        self.editing_text = gui.add_markdown("Select a part to show its cage.")
        self.target = gui.add_dropdown("Edits act on", [PART, FINGER])
        self.target.on_update(studio.handler(lambda: self.selected(studio.selected)))
        self.direction = gui.add_dropdown("Shear and bend", ["across", "through"])
        # a new direction is a new edit: the shear or bend made so far is kept
        self.direction.on_update(studio.handler(self._end_slider_edits))
        self.sliders = {}
        for op, (low, high, step, neutral) in SLIDERS.items():
            label = f"{op} (mm)" if op in ("shear", "bend") else f"{op} (×)"
            slider = gui.add_slider(label, min=low, max=high, step=step, initial_value=neutral)
            slider.on_update(self._slider_handler(op))
            self.sliders[op] = slider
        self.accepted = {op: spec[3] for op, spec in SLIDERS.items()}

    # -- the cage and its handles -------------------------------------------------------------

    def nodes(self, node: str | None) -> list[int]:
        """The components the cage and the edits are for: the part, or its finger."""
        if node is None:
            return []
        assembly = self.studio.state.assembly
        if self.target.value == FINGER:
            finger = finger_of(self.studio, node)
            if finger is not None:
                return finger_nodes(assembly, finger)
        return [assembly.design.node(node).id]

    def selected(self, node: str | None, keep_live: bool = False) -> None:
        """Show the cage of ``node`` (or its finger); sliders start again from neutral unless
        the update is the panel's own edit in progress."""
        if not (keep_live and self.editing):
            self._reset_sliders()
        if not keep_live:
            self.dragging = None  # a drag whose end never came (a tab closed mid-drag)
        from handloom.parts.cage import CELL_FACES

        assembly = self.studio.state.assembly
        points = self.studio.state.shape.points
        ids = set(self.nodes(node))
        names = ", ".join(assembly.placed[n].name for n in sorted(ids))
        self.editing_text.content = (
            f"Cage of {names}: drag a handle, or move a slider." if ids
            else "Select a part to show its cage."
        )  # fmt: skip
        segments = []
        for owner, cell in assembly.cage.cells:
            if owner in ids:
                for face in CELL_FACES.values():
                    ring = [cell[i] for i in face]
                    edges = zip(ring, ring[1:] + ring[:1], strict=True)
                    segments += [(points[a], points[b]) for a, b in edges]
        if self.lines is not None:
            self.lines.remove()
            self.lines = None
        if segments:
            self.lines = self.studio.server.scene.add_line_segments(
                "/cage/lines", (np.array(segments) * SCALE).astype(np.float32),
                colors=(60, 110, 240), thickness=0.0008,
            )  # fmt: skip
        wanted = sorted({int(v) for n in ids for v in assembly.cage.index[n]})
        for vertex in [v for v in self.handles if v not in wanted]:
            self.handles.pop(vertex).remove()
        for vertex in wanted:
            x, y, z = (float(c) * SCALE for c in points[vertex])
            at = (x, y, z)
            handle = self.handles.get(vertex)
            if handle is None:
                handle = self.studio.server.scene.add_transform_controls(
                    f"/cage/v{vertex}", scale=0.02, disable_rotations=True, position=at
                )
                handle.on_update(self._drag_handler(vertex))
                self.handles[vertex] = handle
            elif vertex != self.dragging and not np.allclose(handle.position, at, atol=1e-9):
                handle.position = at

    # -- dragging a handle ----------------------------------------------------------------------
    # viser stores each pose the browser sends in the handle before it calls back, and the
    # callbacks may run late or out of order: each reads the handle's latest pose, and the
    # panel never writes a pose back into a handle being dragged unless a move was refused.

    def _drag_handler(self, vertex: int) -> Any:
        def dragged(_event: Any) -> None:
            # whatever the phase: even "end" may come before the last "update"
            with self.studio.lock:
                handle = self.handles.get(vertex)
                if handle is None:
                    return
                self.dragging = vertex
                self.drag(vertex, np.array(handle.position) / SCALE)
                self.studio.later(f"drag {vertex}", lambda: self._dropped(vertex))

        return dragged

    def _dropped(self, vertex: int) -> None:
        """A drag has paused: it is one edit, and the handles go where the points are."""
        if self.dragging == vertex:
            self.dragging = None
            self.studio.state.finish_live_edit()
            self.selected(self.studio.selected, keep_live=True)

    def drag(self, vertex: int, to: np.ndarray) -> None:
        """Move a cage control point (mm) as part of one drag; a refused move puts the handle
        back where the point is."""
        state = self.studio.state
        if np.array_equal(state.shape.points[vertex], to):
            return
        self._end_slider_edits()
        edit = Edit(op="move", vertex=vertex, to=(float(to[0]), float(to[1]), float(to[2])))
        self.editing = True
        try:
            done = self.studio.do(lambda: state.edit_shape(edit, live=f"move {vertex}"))
        finally:
            self.editing = False
        handle = self.handles.get(vertex)
        if not done and handle is not None and np.allclose(handle.position, to * SCALE):
            handle.position = state.shape.points[vertex] * SCALE  # unless a newer pose came

    # -- the named edits as sliders -----------------------------------------------------------

    def _reset_sliders(self) -> None:
        for op in self.sliders:
            self._set_quietly(op, SLIDERS[op][3])
        self.studio.state.finish_live_edit()

    def _end_slider_edits(self, but: str | None = None) -> None:
        """End the sliders' edits in progress (all, or all but ``but``'s): they keep their
        effect, and their sliders return to neutral."""
        done = [o for o, v in self.accepted.items() if o != but and v != SLIDERS[o][3]]
        if done:
            self.studio.state.finish_live_edit()
            for op in done:
                self._set_quietly(op, SLIDERS[op][3])

    def _slider_handler(self, op: str) -> Any:
        def moved(_event: object) -> None:
            if self.quiet:
                return
            with self.studio.lock:  # the slider's latest value, as for a handle's pose
                self.slide(op, float(self.sliders[op].value))

        return moved

    def slide(self, op: str, value: float) -> None:
        """Make the edit ``op`` by ``value`` on the selected part (or finger), replacing this
        slider's edit in progress; refused, the slider goes back to its last accepted value.
        Moving another slider (or a handle) first ends the earlier one's edit: it keeps its
        effect and its slider returns to neutral."""
        if value == self.accepted[op]:
            return  # made already (a late callback for a value handled before)
        self._end_slider_edits(but=op)
        self.editing = True
        try:
            done = self.studio.do(
                lambda: self.studio.state.edit_shape(self._edit(op, value), live=f"slider {op}")
            )
        finally:
            self.editing = False
        if done:
            self.accepted[op] = value
        elif self.sliders[op].value == value:  # back, unless a newer value came meanwhile
            self._set_quietly(op, self.accepted[op])

    def _set_quietly(self, op: str, value: float) -> None:
        self.accepted[op] = value
        self.quiet = True
        try:
            self.sliders[op].value = value  # type: ignore[misc]
        finally:
            self.quiet = False

    def _edit(self, op: str, value: float) -> Edit:
        node = self.studio.selected
        if node is None:
            raise StudioError("select a part first")
        finger = finger_of(self.studio, node) if self.target.value == FINGER else None
        where: dict[str, Any] = {"finger": finger} if finger is not None else {"part": node}
        direction = str(self.direction.value) if op in ("shear", "bend") else None
        return Edit(op=op, by=value, direction=direction, **where)
