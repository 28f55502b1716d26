"""The Studio's Touch mode: add a cover on a chain with the sides it wraps; its stitch mesh is
drawn on the 3D hand and as the flat pattern; clicking a stitch on the hand toggles it as a
sensing point; the realised points (and any crossing nobody asked for) are reported."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from handloom.errors import HandloomError
from handloom.studio.panel_host import PanelHost, panel_svg
from handloom.studio.scene import SCALE
from handloom.studio.state import StudioError, Update

if TYPE_CHECKING:
    from handloom.knit.programs import CoverKnit

SIDES = ("left", "palmar", "right", "dorsal", "tip")
NO_COVER = "(none)"


class TouchPanel:
    def __init__(self, studio: PanelHost) -> None:
        gui = studio.gui
        self.studio = studio
        self.shown: tuple[CoverKnit, Any] | None = None  # the cover drawn, and its mesh
        self.handle: Any = None
        self.hidden = False  # the designer chose to show no cover
        self.cover_name = gui.add_text("Cover name", "cover1")
        self.cover_from = gui.add_text("From part", "")
        self.cover_to = gui.add_text("To part (optional)", "")
        self.side_boxes = {
            side: gui.add_checkbox(side, side in ("left", "palmar", "right", "tip"))
            for side in SIDES
        }
        gui.add_button("Add cover").on_click(studio.handler(self.add_cover))
        self.cover_choice = gui.add_dropdown("Show cover", [NO_COVER])
        self.cover_choice.on_update(studio.handler(self.show_cover))
        gui.add_button("Remove this cover").on_click(studio.handler(self.remove_cover))
        self.report = gui.add_markdown("Click a stitch of the shown cover to toggle it.")
        self.pattern = gui.add_html("")

    def add_cover(self) -> Update:
        from handloom.design_file import CoverRecord

        start = self.cover_from.value.strip() or (self.studio.selected or "")
        sides = tuple(side for side, box in self.side_boxes.items() if box.value)
        fields: dict[str, Any] = {"name": self.cover_name.value.strip(), "start": start,
                                  "sides": sides}  # fmt: skip
        if self.cover_to.value.strip():
            fields["end"] = self.cover_to.value.strip()
        try:
            record = CoverRecord.model_validate(fields)
        except ValueError as error:
            raise StudioError(str(error).splitlines()[-1]) from error
        update = self.studio.state.add_cover(record)
        self.refresh(record.name)
        return update

    def remove_cover(self) -> Update:
        return self.studio.state.remove_cover(str(self.cover_choice.value))

    def refresh(self, show: str | None = None) -> None:
        """List the covers and draw the chosen one (``show``, or the one shown before)."""
        sensors = self.studio.state.current.sensors
        names = [c.name for c in sensors.covers] if sensors else []
        keep = show if show is not None else self.cover_choice.value
        if keep == NO_COVER and show is None and not self.shown and not self.hidden and names:
            keep = names[0]  # a design's first cover is shown when it opens
        self.cover_choice.options = [*names, NO_COVER]  # (none) hides the cover
        if keep in names and self.cover_choice.value != keep:
            self.cover_choice.value = keep  # type: ignore[misc]  # draws it
            return
        self.show_cover()

    def show_cover(self) -> None:
        from handloom.knit.cover_model import cover_trimesh
        from handloom.knit.pattern_svg import pattern_svg
        from handloom.knit.programs import knit_covers

        if self.handle is not None:
            self.handle.remove()
            self.handle = None
        self.shown = None
        state = self.studio.state
        sensors = state.current.sensors
        name = self.cover_choice.value
        if sensors is None or name not in [c.name for c in sensors.covers]:
            self.hidden = bool(sensors and sensors.covers)
            self.report.content = (
                "No cover shown." if self.hidden
                else "No cover yet: select a part, pick sides, *Add cover*."
            )  # fmt: skip
            self.pattern.content = ""
            return
        single = sensors.model_copy(update={"covers": tuple(c for c in sensors.covers
                                                             if c.name == name)})  # fmt: skip
        try:
            knit = knit_covers(state.assembly, state.shape, single, cache=state.knit_cache())[0]
        except HandloomError as error:  # the design changed under it: say so, keep going
            self.report.content = f"**Cover {name} cannot be made now:** {error}"
            self.pattern.content = ""
            self.studio.note(str(error))
            return
        mesh = cover_trimesh(knit)
        self.handle = self.studio.scene.add_mesh_trimesh("/cover", mesh, scale=SCALE)
        self.handle.on_click(self._clicked)
        self.shown = (knit, mesh)
        matrix = knit.matrix
        extra = len(matrix.unasked)
        self.report.content = (
            f"cover **{name}**: {len(knit.mesh.courses)} courses, {knit.mesh.loop_count} "
            f"stitches; {len(matrix.rows)} rows × {len(matrix.columns)} columns → "
            f"{len(matrix.points)} sensing points"
            + (f", **{extra} not asked for**" if extra else "")
            + ". Click a stitch on the hand to toggle it."
        )
        self.pattern.content = panel_svg(pattern_svg(knit), "handloom-pattern")

    def _clicked(self, event: Any) -> None:
        origin, direction = np.array(event.ray_origin), np.array(event.ray_direction)
        self.studio.do(lambda: self.toggle_at(origin, direction))

    def toggle_at(self, origin: np.ndarray, direction: np.ndarray) -> Update:
        """Toggle the stitch of the shown cover that a ray (in the viewer's units) hits."""
        if self.shown is None:
            raise StudioError("show a cover first")
        knit, mesh = self.shown
        hit = mesh.ray.intersects_first(origin[None] / SCALE, direction[None])
        if hit[0] < 0:
            raise StudioError("that click missed the cover")
        stitch = knit.mesh.stitches[int(mesh.metadata["stitch_of_face"][hit[0]])]
        return self.studio.state.toggle_stitch(knit.record.name, stitch.course, stitch.needle)

    def updated(self, update: Update) -> None:
        shown = set(self.shown[0].pattern.nodes) if self.shown else set()
        if update.all or update.sensors:
            self.refresh()
        elif update.shape and shown & update.nodes:
            # the shown cover is on what moved: remade once the gesture pauses
            self.studio.later("cover", self.refresh)
