"""The Studio in the browser: a viser server over a :class:`StudioState`.

One scene and one panel are shared by every open tab, so all tabs see the same design. The
panel's handlers only call the state's methods; the state tells the server what changed and the
server redraws just those components. Errors from refused edits are shown in the panel; the
design stays as it was.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from handloom.design import Step
from handloom.errors import HandloomError
from handloom.shape import Edit
from handloom.studio_scene import SceneCache
from handloom.studio_state import StudioState, Update

SCALE = 0.001  # the hand is in mm; viser's camera is set for metres
EDITS = ("lengthen", "widen", "thicken", "taper", "shear", "bend")


class Studio:
    def __init__(self, state: StudioState, host: str = "127.0.0.1", port: int = 8080) -> None:
        import viser

        self.state = state
        self.host = host
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.selected: str | None = None
        self.handles: dict[str, Any] = {}
        self._rules: dict[str, Step] = {}
        self.shown_cover: tuple[Any, Any] | None = None
        self.cache = SceneCache()
        self._build_panel()
        self.redraw()
        self._frame_camera()
        self._refresh_covers()
        state.listeners.append(self._on_update)

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.server.get_port()}"

    # -- panel --------------------------------------------------------------------------------

    def _build_panel(self) -> None:
        gui = self.server.gui
        self.status = gui.add_markdown(self._title())
        self.message = gui.add_markdown("Click a green part to grow the hand from it.")
        with gui.add_folder("File"):
            self.path_text = gui.add_text("File", str(self.state.path or "hand.json"))
            save = gui.add_button("Save")
            save.on_click(lambda _: self._do(lambda: self._save()))
            reopen = gui.add_button("Open")
            reopen.on_click(
                lambda _: self._do(lambda: self.state.reopen(Path(self.path_text.value)))
            )
            undo = gui.add_button("Undo")
            undo.on_click(lambda _: self._do(self.state.undo))
            redo = gui.add_button("Redo")
            redo.on_click(lambda _: self._do(self.state.redo))
        tabs = gui.add_tab_group()
        with tabs.add_tab("Grammar"):
            self.selected_text = gui.add_markdown("Nothing selected.")
            self.rule_choice = gui.add_dropdown("Rule", ["(select a part)"])
            apply = gui.add_button("Apply rule")
            apply.on_click(lambda _: self._do(self._apply))
            self.graph = gui.add_html(self._graph_html())
        with tabs.add_tab("Shape"):
            self.edit_choice = gui.add_dropdown("Edit", list(EDITS))
            self.edit_by = gui.add_slider("By", min=0.5, max=2.0, step=0.05, initial_value=1.1)
            edit = gui.add_button("Apply edit to the selected part")
            edit.on_click(lambda _: self._do(self._edit))
        with tabs.add_tab("Touch"):
            self.cover_name = gui.add_text("Cover name", "cover1")
            self.cover_from = gui.add_text("From part", "")
            self.side_boxes = {
                side: gui.add_checkbox(side, side in ("left", "palmar", "right", "tip"))
                for side in ("left", "palmar", "right", "dorsal", "tip")
            }
            add = gui.add_button("Add cover")
            add.on_click(lambda _: self._do(self._add_cover))
            self.cover_choice = gui.add_dropdown("Show cover", ["(none)"])
            self.cover_choice.on_update(lambda _: self._do(self._show_cover))
            self.cover_report = gui.add_markdown("Click a stitch of the shown cover to toggle it.")
        with tabs.add_tab("Make"):
            self.export_text = gui.add_text("Folder", "build/studio")
            export = gui.add_button("Export fabrication package")
            export.on_click(lambda _: self._do(self._export))
            self.export_report = gui.add_markdown("")

    def _graph_html(self) -> str:
        """The design graph, drawn as `handloom graph` draws it, scaled to the panel."""
        from handloom.graph_svg import render_svg

        svg = render_svg(self.state.current.design)
        svg = re.sub(r'<svg([^>]*?) width="[^"]*" height="[^"]*"', r'<svg\1 width="100%"', svg,
                     count=1)  # fmt: skip
        return f'<div class="handloom-graph">{svg}</div>'

    def _title(self) -> str:
        design = self.state.current.design
        where = self.state.path or "unsaved"
        state = "complete" if design.complete else f"{len(design.open_symbols())} open"
        mark = " (unsaved changes)" if self.state.dirty else ""
        return f"**handloom Studio** · `{where}`{mark} · {len(design.nodes)} parts, {state}"

    def _do(self, action: Any) -> None:
        try:
            result = action()
        except HandloomError as error:
            self.message.content = f"**Refused:** {error}"
            return
        if isinstance(result, Update):
            self.message.content = result.what
        self.status.content = self._title()

    # -- actions ------------------------------------------------------------------------------

    def select(self, node: str) -> None:
        self.selected = node
        self.show_cage(node)
        here = self.state.rules_at(node)
        self._rules = {a.step.describe(): a.step for a in here}
        options = list(self._rules) or ["(no rule applies here)"]
        self.rule_choice.options = options
        self.rule_choice.value = options[0]  # type: ignore[misc]
        self.selected_text.content = f"Selected **{node}**: {len(here)} rule application(s)"

    def _apply(self) -> Update:
        step = self._rules.get(self.rule_choice.value)
        if step is None:
            raise HandloomError("select a green part, then a rule that applies there")
        return self.state.apply(step)

    def _edit(self) -> Update:
        if self.selected is None:
            raise HandloomError("select a part first")
        edit = Edit(op=self.edit_choice.value, part=self.selected, by=float(self.edit_by.value))
        return self.state.edit_shape(edit)

    def _add_cover(self) -> Update:
        from handloom.design_file import CoverRecord

        start = self.cover_from.value.strip() or (self.selected or "")
        sides = tuple(side for side, box in self.side_boxes.items() if box.value)
        try:
            record = CoverRecord.model_validate(
                {"name": self.cover_name.value.strip(), "start": start, "sides": sides}
            )
        except ValueError as error:
            raise HandloomError(str(error).splitlines()[-1]) from error
        update = self.state.add_cover(record)
        self._refresh_covers(record.name)
        return update

    def _refresh_covers(self, show: str | None = None) -> None:
        sensors = self.state.current.sensors
        names = [c.name for c in sensors.covers] if sensors else []
        self.cover_choice.options = names or ["(none)"]
        if show is not None and show in names:
            self.cover_choice.value = show  # type: ignore[misc]
        self._show_cover()

    def _show_cover(self) -> None:
        from handloom.cover_model import cover_trimesh
        from handloom.knit_files import knit_covers

        old = self.handles.pop("cover", None)
        if old is not None:
            old.remove()
        self.shown_cover = None
        sensors = self.state.current.sensors
        name = self.cover_choice.value
        if sensors is None or name not in [c.name for c in sensors.covers]:
            return
        single = sensors.model_copy(update={"covers": tuple(c for c in sensors.covers
                                                             if c.name == name)})  # fmt: skip
        shape = self.state.shape if self.state.current.shape is not None else None
        knit = knit_covers(self.state.assembly, shape, single)[0]
        mesh = cover_trimesh(knit)
        handle = self.server.scene.add_mesh_trimesh("/cover", mesh, scale=SCALE)
        handle.on_click(self._stitch_clicked)
        self.handles["cover"] = handle
        self.shown_cover = (knit, mesh)
        extra = len(knit.matrix.unasked)
        self.cover_report.content = (
            f"cover **{name}**: {len(knit.mesh.courses)} courses, {knit.mesh.loop_count} "
            f"stitches; {len(knit.matrix.rows)} rows × {len(knit.matrix.columns)} columns → "
            f"{len(knit.matrix.points)} sensing points"
            + (f", **{extra} not asked for**" if extra else "")
        )

    def _stitch_clicked(self, event: Any) -> None:
        self._do(lambda: self.toggle_at(np.array(event.ray_origin), np.array(event.ray_direction)))

    def toggle_at(self, origin: np.ndarray, direction: np.ndarray) -> Update:
        """Toggle the stitch of the shown cover that a ray (in the viewer's units) hits."""
        if self.shown_cover is None:
            raise HandloomError("show a cover first")
        knit, mesh = self.shown_cover
        hit = mesh.ray.intersects_first(origin[None] / SCALE, direction[None])
        if hit[0] < 0:
            raise HandloomError("that click missed the cover")
        stitch = knit.mesh.stitches[int(mesh.metadata["stitch_of_face"][hit[0]])]
        return self.state.toggle_stitch(knit.record.name, stitch.course, stitch.needle)

    def _reopen(self) -> None:
        self.state.reopen(Path(self.path_text.value))

    def _save(self) -> Update:
        self.state.save(Path(self.path_text.value))
        return Update(f"saved {self.state.path}")

    def _export(self) -> Update:
        from handloom.build import build

        folder = Path(self.export_text.value)
        lines: list[str] = []

        def tell(what: str, done: int, total: int) -> None:
            self.export_report.content = f"{what}: {done}/{total}"

        result = build(
            self.state.current.design, folder, shape=self.state.shape,
            sensors=self.state.current.sensors, progress=tell, title=folder.name,
        )  # fmt: skip
        lines += [f"- **check failed:** {p}" for p in result.problems]
        lines += [f"- warning: {w}" for w in result.warnings]
        self.export_report.content = "\n".join(lines) or "every check passed"
        return Update(f"exported to {folder}")

    # -- scene --------------------------------------------------------------------------------

    def redraw(self, only: frozenset[str] | None = None) -> None:
        """(Re)draw the components: all, or those of the nodes in ``only`` (by name)."""
        meshes = self.cache.meshes(self.state, only)
        for name in list(self.handles):
            if name.startswith(("cover", "cage")):
                continue
            if only is None or name.split()[0] in only:
                self.handles.pop(name).remove()
        for mesh in meshes:
            handle = self.server.scene.add_mesh_simple(
                f"/hand/{mesh.node.replace(' ', '_')}",
                mesh.vertices.astype(np.float32),
                mesh.faces.astype(np.uint32),
                color=mesh.colour,
                scale=SCALE,
            )
            handle.on_click(self._click_handler(mesh.node.split()[0]))
            self.handles[mesh.node] = handle

    def _click_handler(self, node: str) -> Any:
        def clicked(_event: object) -> None:
            self.select(node)

        return clicked

    # -- the cage of the selected part: its edges, and a handle on every control point --------

    def show_cage(self, node: str | None) -> None:
        for name in [n for n in self.handles if n.startswith("cage")]:
            self.handles.pop(name).remove()
        if node is None:
            return
        from handloom.cage import CELL_FACES

        assembly = self.state.assembly
        node_id = assembly.design.node(node).id
        points = self.state.shape.points
        segments = []
        for owner, cell in assembly.cage.cells:
            if owner != node_id:
                continue
            for face in CELL_FACES.values():
                ids = [cell[i] for i in face]
                ring = zip(ids, ids[1:] + ids[:1], strict=True)
                segments += [(points[a], points[b]) for a, b in ring]
        lines = np.array(segments) * SCALE
        self.handles["cage lines"] = self.server.scene.add_line_segments(
            "/cage/lines", lines.astype(np.float32), colors=(60, 110, 240), thickness=0.0008
        )
        for vertex in sorted({int(v) for v in assembly.cage.index[node_id]}):
            handle = self.server.scene.add_transform_controls(
                f"/cage/v{vertex}", scale=0.02, disable_rotations=True,
                position=tuple(points[vertex] * SCALE),
            )  # fmt: skip
            handle.on_update(self._drag_handler(vertex))
            self.handles[f"cage v{vertex}"] = handle

    def _drag_handler(self, vertex: int) -> Any:
        def dragged(event: Any) -> None:
            self.drag(vertex, np.array(event.target.position) / SCALE)

        return dragged

    def drag(self, vertex: int, to: np.ndarray) -> None:
        """Move a cage control point (mm); a refused move puts the handle back."""
        edit = Edit(op="move", vertex=vertex, to=(float(to[0]), float(to[1]), float(to[2])))
        self._do(lambda: self.state.edit_shape(edit))
        handle = self.handles.get(f"cage v{vertex}")
        if handle is not None:
            handle.position = tuple(self.state.shape.points[vertex] * SCALE)

    def _frame_camera(self) -> None:
        """Start every new tab looking at the whole hand, from the palmar side and below."""
        points = np.vstack([m.vertices for m in self.cache.meshes(self.state)]) * SCALE
        lo, hi = points.min(axis=0), points.max(axis=0)
        centre, size = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) + 0.05
        camera = self.server.initial_camera
        camera.look_at = tuple(centre)
        camera.position = tuple(centre + np.array([0.0, -0.5, 0.7]) * size)
        camera.up = (0.0, 1.0, 0.0)

    def _on_update(self, update: Update) -> None:
        if update.all or (update.nodes and not update.shape):  # the derivation changed
            self.graph.content = self._graph_html()
        if update.all:
            self.redraw()
        elif update.nodes:
            self.redraw(update.nodes)  # a rule or a shape edit: just the parts it touched
        if update.shape and self.selected is not None:  # joints settle: handles follow
            points = self.state.shape.points
            for name, handle in self.handles.items():
                if name.startswith("cage v"):
                    handle.position = tuple(points[int(name[6:])] * SCALE)
        shown = set(self.shown_cover[0].pattern.nodes) if self.shown_cover else set()
        if update.all or update.sensors or (update.shape and shown & update.nodes):
            self._refresh_covers(self.cover_choice.value)
        if self.selected is not None:
            try:
                self.select(self.state.current.design.node(self.selected).name)
            except HandloomError:
                self.selected = None

    def stop(self) -> None:
        self.server.stop()
