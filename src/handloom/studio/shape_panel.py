"""The Studio's Shape mode: the cage of the selected part (or of its whole finger) with a handle
on every control point (shown when asked for, sized to the part), and the named edits as sliders
that act as they move, each with a box for an exact value. Joints settle on every move; a move
the library refuses is undone on screen, with its reason shown.

A slider reads as the edit made since the part was selected: moving it again replaces its
earlier edit, and a handle's drag (from grabbing it to letting go) is one edit too, so each
gesture is one step to undo. A typed value applies on Enter, and only then (each keystroke
reaches the server, and a value half typed is no value), checked as a number in the slider's
range; a refused one leaves the edit before it in place."""

from __future__ import annotations

import asyncio
import math
import threading
from typing import Any

import numpy as np

from handloom.shape.control_points import ShapeRefused
from handloom.shape.edits import Edit, finger_nodes
from handloom.studio.panel_host import PanelHost
from handloom.studio.scene import SCALE
from handloom.studio.state import StudioError, Update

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
HANDLE_SIZE = 0.5  # of the part's size: a handle big enough to grab, small beside the part
# viser draws a number box beside each slider that sends every keystroke as a value (typing
# "100" moves the slider to 1, then 10…): the Studio hides it and gives each slider a box of
# its own, below it, that applies on Enter.
HIDE_SLIDER_BOXES = (
    "<style>.mantine-Slider-root + .mantine-NumberInput-root { display: none; }</style>"
)


def number_text(value: float) -> str:
    return f"{value:g}"


def typed_value(op: str, text: str, accepted: float) -> float:
    """The number typed in ``op``'s box, checked in its slider's range; refused in the
    Studio's words, saying what the shape keeps."""
    low, high, _, _ = SLIDERS[op]
    unit = "mm at the tip" if op in ("shear", "bend") else "a factor"
    keeps = f"the shape keeps {op} {number_text(accepted)}"
    if not text.strip():
        raise StudioError(f"{op}: type a number from {number_text(low)} to "
                          f"{number_text(high)}; {keeps}")  # fmt: skip
    try:
        value = float(text.strip())
    except ValueError:
        raise StudioError(f"{op}: “{text.strip()}” is not a number; {keeps}") from None
    if not math.isfinite(value) or not low <= value <= high:
        raise StudioError(
            f"{op} takes {unit} from {number_text(low)} to {number_text(high)}: "
            f"{text.strip()} is outside that; {keeps}"
        )
    return value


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
        gui = studio.gui
        self.studio = studio
        self.handles: dict[int, Any] = {}  # control point → its transform control
        self.sizes: dict[int, float] = {}  # control point → its handle's size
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
        self.show_handles = gui.add_checkbox("Show the cage's handles", False)
        self.show_handles.on_update(
            studio.handler(lambda: self.selected(studio.selected, keep_live=True))
        )
        gui.add_html(HIDE_SLIDER_BOXES)
        self.sliders = {}
        self.boxes: dict[str, Any] = {}  # op → its box for a typed value
        self.typed: dict[str, str] = {}  # op → text typed and not applied yet
        with gui.add_form(None) as form:  # Enter in a box submits the form
            for op, (low, high, step, neutral) in SLIDERS.items():
                label = f"{op} (mm)" if op in ("shear", "bend") else f"{op} (×)"
                slider = gui.add_slider(label, min=low, max=high, step=step,
                                        initial_value=neutral)  # fmt: skip
                slider.on_update(self._slider_handler(op))
                self.sliders[op] = slider
                box = gui.add_text(f"{op} =", number_text(neutral),
                                   hint=f"type a value from {number_text(low)} to "
                                        f"{number_text(high)}, then Enter")  # fmt: skip
                box.on_update(self._box_handler(op))
                self.boxes[op] = box
        form.on_submit(studio.handler(self.apply_typed))
        self.accepted = {op: spec[3] for op, spec in SLIDERS.items()}
        self._gestures = threading.Lock()  # the poses that came in, and the worker on them
        self._poses: dict[int, np.ndarray] = {}  # vertex → its newest pose (mm), not yet made
        self._ended: set[int] = set()  # vertices let go, whose drag is still to finish
        self._working = False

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
            self.lines = self.studio.scene.add_line_segments(
                "/cage/lines", (np.array(segments) * SCALE).astype(np.float32),
                colors=(60, 110, 240), thickness=0.0008,
            )  # fmt: skip
        wanted = sorted({int(v) for n in ids for v in assembly.cage.index[n]})
        if not self.show_handles.value:
            wanted = []
        size = HANDLE_SIZE * SCALE * self._part_size(ids)
        for vertex in [v for v in self.handles if v not in wanted or self.sizes[v] != size]:
            self.handles.pop(vertex).remove()
        for vertex in wanted:
            x, y, z = (float(c) * SCALE for c in points[vertex])
            at = (x, y, z)
            handle = self.handles.get(vertex)
            if handle is None:
                handle = self.studio.scene.add_transform_controls(
                    f"/cage/v{vertex}", scale=size, disable_rotations=True, position=at
                )
                handle.on_update(self._drag_handler(vertex))
                self.handles[vertex] = handle
                self.sizes[vertex] = size
            elif vertex != self.dragging and not np.allclose(handle.position, at, atol=1e-9):
                handle.position = at

    def updated(self, update: Update) -> None:
        if update.all or update.nodes or update.shape:  # not a save: sliders stay put
            self.selected(self.studio.selected, keep_live=True)  # joints settle: handles follow

    # -- dragging a handle ----------------------------------------------------------------------
    # viser stores each pose the browser sends in the handle before it calls back, and the
    # callbacks may run late or out of order: each reads the handle's latest pose, and the
    # panel never writes a pose back into a handle being dragged unless a move was refused.

    def _part_size(self, ids: set[int]) -> float:
        """The size (mm) of the components shown, the median of their middle extents: what
        a handle is sized to."""
        if not ids:
            return 20.0
        assembly, points = self.studio.state.assembly, self.studio.state.shape.points
        sizes = [float(np.median(np.ptp(points[assembly.cage.index[n]], axis=0))) for n in ids]
        return max(float(np.median(sizes)), 2.0)

    def _drag_handler(self, vertex: int) -> Any:
        async def dragged(event: Any) -> None:
            # on viser's event loop, so the phases come in order; the work is done on a thread,
            # for the newest pose only: a slow check never queues up behind the hand
            with self._gestures:
                if event.phase == "start":
                    self.dragging = vertex
                self._poses[vertex] = np.array(event.target.position) / SCALE
                if event.phase == "end":
                    self._ended.add(vertex)
                if self._working:
                    return
                self._working = True
            asyncio.get_running_loop().run_in_executor(None, self._work_on_drags)

        return dragged

    def _work_on_drags(self) -> None:
        while True:
            with self._gestures:
                poses, ended = self._poses, self._ended
                self._poses, self._ended = {}, set()
                if not poses and not ended:
                    self._working = False
                    return
            with self.studio.lock:
                for vertex, to in poses.items():
                    if vertex in self.handles:
                        self.dragging = vertex
                        self.drag(vertex, to)
                for vertex in ended:
                    self._dropped(vertex)

    def _dropped(self, vertex: int) -> None:
        """The handle was let go: the drag is one edit, and the handles go where the points
        are (back, if its last pose was refused)."""
        if self.dragging == vertex:
            self.dragging = None
        self.studio.state.finish_live_edit()
        handle = self.handles.get(vertex)
        if handle is not None:
            handle.position = tuple(self.studio.state.shape.points[vertex] * SCALE)
        self.selected(self.studio.selected, keep_live=True)

    def drag(self, vertex: int, to: np.ndarray) -> bool:
        """Move a cage control point (mm) as part of one drag. A refused pose is said at once,
        while the handle is still in hand; the point stays at its last good place."""
        state = self.studio.state
        if np.array_equal(state.shape.points[vertex], to):
            return True
        self._end_slider_edits()
        edit = Edit(op="move", vertex=vertex, to=(float(to[0]), float(to[1]), float(to[2])))

        def move() -> Any:
            try:
                return state.edit_shape(edit, live=f"move {vertex}")
            except StudioError as error:
                raise StudioError(f"{error}. The point stays at its last good place; let go "
                                  "and the handle goes back there") from error  # fmt: skip

        self.editing = True
        try:
            return self.studio.do(move)
        finally:
            self.editing = False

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
            if op not in self.typed and self.boxes[op].value != number_text(value):
                self.quiet = True
                try:
                    self.boxes[op].value = number_text(value)
                finally:
                    self.quiet = False
        elif self.sliders[op].value == value:  # back, unless a newer value came meanwhile
            self._set_quietly(op, self.accepted[op])

    def _set_quietly(self, op: str, value: float) -> None:
        self.accepted[op] = value
        self.quiet = True
        try:
            self.sliders[op].value = value  # type: ignore[misc]
            self.typed.pop(op, None)
            if self.boxes[op].value != number_text(value):
                self.boxes[op].value = number_text(value)
        finally:
            self.quiet = False

    # -- typed values -------------------------------------------------------------------------

    def _box_handler(self, op: str) -> Any:
        def typed(_event: object) -> None:
            if self.quiet:
                return
            with self.studio.lock:
                text = str(self.boxes[op].value)
                if text == number_text(self.accepted[op]):
                    self.typed.pop(op, None)
                else:
                    self.typed[op] = text  # each keystroke: kept, applied on Enter

        return typed

    def apply_typed(self, only: str | None = None) -> None:
        """Apply the values typed and not applied yet (Enter). A value that is not a number in
        the slider's range is refused, the edit before it stays and its box shows the value
        the shape keeps."""
        for op in [o for o in list(self.typed) if only is None or o == only]:
            text = self.typed.pop(op)
            try:
                value = typed_value(op, text, self.accepted[op])
            except StudioError:
                self._set_quietly(op, self.accepted[op])
                raise
            if value != self.accepted[op]:
                self.slide(op, value)
            if self.accepted[op] == value:
                self._set_quietly(op, value)
            else:  # the library refused it: the box says what the shape keeps
                self._set_quietly(op, self.accepted[op])

    def _edit(self, op: str, value: float) -> Edit:
        node = self.studio.selected
        if node is None:
            raise StudioError("select a part first")
        finger = finger_of(self.studio, node) if self.target.value == FINGER else None
        where: dict[str, Any] = {"finger": finger} if finger is not None else {"part": node}
        direction = str(self.direction.value) if op in ("shear", "bend") else None
        return Edit(op=op, by=value, direction=direction, **where)
