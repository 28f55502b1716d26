"""The Studio's document: one design (derivation, shape, sensors) being edited, with undo and redo
over every kind of edit, and the file it came from. No browser here: the Studio's views call these
methods and redraw what each returned :class:`Update` names.

Every edit is checked as the command line checks it (a rule that collides or that the shape
cannot follow, a shape edit that would not print, a sensing stitch no column can hold). A refused
edit raises with the reason and leaves the document as it was.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from handloom.design_file import (
    CoverRecord,
    SensorsRecord,
    ShapeRecord,
    kept_sensors,
    kept_shape,
    load_design,
    save_design,
)
from handloom.errors import HandloomError
from handloom.grammar.derivation import Application, apply_step
from handloom.grammar.design import Design, Step, empty_design
from handloom.grammar.rules import REFERENCE_GRAMMAR, reference_grammar
from handloom.knit.programs import KnitCache
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.fitting_steps import fitting_steps, refuse_collision
from handloom.shape.checks import moved_nodes
from handloom.shape.control_points import Shape
from handloom.shape.edits import Edit, apply_edit
from handloom.shape.record import edits_from_record, record_from_shape, shape_from_record


class StudioError(HandloomError):
    """An edit the Studio refuses; the message says why. The document is unchanged."""


@dataclass(frozen=True)
class Snapshot:
    """Everything a design file holds."""

    design: Design
    grammar: str = REFERENCE_GRAMMAR
    shape: ShapeRecord | None = None
    sensors: SensorsRecord | None = None


@dataclass(frozen=True)
class Update:
    """What an edit changed, for the views: the components to redraw (by node name; ``all``
    when the whole hand must be redrawn), and whether the shape or the covers changed."""

    what: str
    nodes: frozenset[str] = frozenset()
    all: bool = False
    shape: bool = False
    sensors: bool = False


def covers_over(design: Design, sensors: SensorsRecord | None, names: set[str]) -> frozenset[str]:
    """The covers that run over any of the named components: palm covers on those cells, and
    finger covers whose chain (from its start, down to its end or the tips) holds one."""
    if sensors is None:
        return frozenset()
    lowered = {n.lower() for n in names}
    out = set()
    for cover in sensors.covers:
        if {c.lower() for c in cover.palm} & lowered:
            out.add(cover.name)
        if cover.start is None:
            continue
        stack = [design.node(cover.start)]
        while stack:
            node = stack.pop()
            if node.name.lower() in lowered:
                out.add(cover.name)
                break
            if cover.end is None or node.name.lower() != cover.end.lower():
                stack.extend(child for _, child in design.ordered_children(node))
    return frozenset(out)


@dataclass(frozen=True)
class Preview:
    """A rule application worked out but not applied: the document it would make, the parts it
    adds and relabels (by name), and the components it touches (to redraw)."""

    step: Step
    snapshot: Snapshot
    assembly: Assembly
    shape: Shape
    touched: frozenset[str]
    added: tuple[str, ...]
    relabelled: tuple[tuple[str, str], ...]  # (old name, new name)
    palm_closed: bool
    covers: frozenset[str] = frozenset()  # the covers over what it touches: they are remade
    notes: tuple[str, ...] = ()  # what that does to their sensing stitches


@dataclass
class StudioState:
    current: Snapshot
    path: Path | None = None
    saved: Snapshot | None = None
    undo_stack: list[tuple[Snapshot, str]] = field(default_factory=list)
    redo_stack: list[tuple[Snapshot, str]] = field(default_factory=list)
    listeners: list[Callable[[Update], None]] = field(default_factory=list)
    _assembly: tuple[Design, Assembly] | None = None
    _shape: tuple[Design, ShapeRecord | None, Shape] | None = None  # checked once per shape
    _preview: tuple[tuple[Snapshot, Step], Preview] | None = None
    _live: tuple[str, Snapshot, ShapeRecord | None, Shape] | None = None  # name, now, base
    _knits: tuple[Design, ShapeRecord | None, KnitCache] | None = None

    # -- files ------------------------------------------------------------------------------

    @classmethod
    def open(cls, path: Path) -> StudioState:
        design, record = load_design(path)
        snapshot = Snapshot(design, record.grammar, record.shape, record.sensors)
        made = cls(snapshot, Path(path), saved=snapshot)
        # a shape the file's cage cannot make is refused here, naming the file, not later
        made._shape = (design, record.shape, shape_from_record(made.assembly, record.shape,
                                                               str(path)))  # fmt: skip
        return made

    @classmethod
    def new(cls) -> StudioState:
        empty = Snapshot(empty_design(reference_grammar()))
        return cls(empty, saved=empty)  # nothing to save until something is done

    @property
    def dirty(self) -> bool:
        return self.current != self.saved

    def save(self, path: Path | None = None) -> Path:
        """Write the design (atomically) to ``path``, or where it came from."""
        target = Path(path) if path is not None else self.path
        if target is None:
            raise StudioError("this design has no file yet: save it as a file first")
        s = self.current
        try:
            save_design(target, s.design, s.grammar, s.shape, s.sensors)
        except OSError as error:
            raise StudioError(f"{target}: cannot write: {error.strerror}") from error
        self.path, self.saved = target, s
        self._tell(Update("saved"))
        return target

    def reopen(self, path: Path) -> Update:
        """Open another file in place (the views redraw everything). A file that cannot be
        opened whole is refused, and this document stays as it was."""
        other = StudioState.open(path)
        self.current, self.path, self.saved = other.current, other.path, other.saved
        self._assembly, self._shape = other._assembly, other._shape
        self.undo_stack.clear()
        self.redo_stack.clear()
        self._live = None
        return self._tell(Update(f"opened {path}", all=True, shape=True, sensors=True))

    # -- derived data -------------------------------------------------------------------------

    @property
    def assembly(self) -> Assembly:
        design = self.current.design
        if self._assembly is None or self._assembly[0] is not design:
            self._assembly = (design, assemble(design))
        return self._assembly[1]

    @property
    def shape(self) -> Shape:
        known, record = self._shape, self.current.shape
        if known is None or known[0] is not self.current.design or known[1] is not record:
            known = (self.current.design, record,
                     shape_from_record(self.assembly, record, "the Studio"))  # fmt: skip
            self._shape = known
        return known[2]

    def knit_cache(self) -> KnitCache:
        """Covers made for the current assembly and shape (a toggle remakes only its cover)."""
        design, shape = self.current.design, self.current.shape
        known = self._knits
        if known is None or known[0] is not design or known[1] is not shape:
            known = self._knits = (design, shape, KnitCache())
        return known[2]

    # -- grammar ------------------------------------------------------------------------------

    def rules_at(self, node: str) -> list[Application]:
        """The rule applications that apply at a node; at a palm cell, also those at ``P``
        (the palm as a whole: closing it)."""
        design = self.current.design
        here = {node.lower()}
        if node.lower() != "p" and design.node(node).cell is not None:
            here.add("p")
        return fitting_steps(design, here)

    def preview(self, step: Step) -> Preview:
        """What applying ``step`` would make, checked as :meth:`apply` checks it, without
        applying it; :class:`StudioError` says why it would be refused."""
        known = self._preview
        if known is not None and known[0][0] is self.current and known[0][1] == step:
            return known[1]
        design = self.current.design
        try:
            updated, change = apply_step(design, step)
            assembly = assemble(updated)
            refuse_collision(updated, change, assembly)  # the check the CLI makes
        except HandloomError as error:
            raise StudioError(str(error)) from error
        shape = kept_shape(updated, self.current.shape)
        try:
            moved = shape_from_record(assembly, shape, "the Studio")
        except HandloomError as error:
            raise StudioError(
                f"{step.describe()}: the hand's shape cannot follow it ({error}); reset the "
                "shape first"
            ) from error
        touched = {updated.nodes[i].name for i in change.added}
        # a relabelled part is drawn anew under its new name, and its old one taken away
        touched |= {f"{name}{i}" for i, old, new in change.relabelled for name in (old, new)}
        target = updated.nodes.get(next(iter(change.added), -1))
        if target is not None and target.parent is not None:
            touched.add(updated.nodes[target.parent].name)
        sensors = kept_sensors(updated, self.current.sensors)
        covered = covers_over(updated, sensors, touched)
        notes = self._cover_notes(covered, sensors, assembly, moved)
        snapshot = replace(self.current, design=updated, shape=shape, sensors=sensors)
        made = Preview(step, snapshot, assembly, moved, frozenset(touched),
                       tuple(updated.nodes[i].name for i in change.added),
                       tuple((f"{old}{i}", f"{new}{i}") for i, old, new in change.relabelled),
                       bool(change.palm_closed), covered, tuple(notes))  # fmt: skip
        self._preview = ((self.current, step), made)
        return made

    def _cover_notes(
        self, covered: frozenset[str], sensors: SensorsRecord | None, assembly: Assembly,
        moved: Shape,
    ) -> list[str]:  # fmt: skip
        """What a rule does to the covers over the parts it touches: they follow relabelled
        parts, and their sensing stitches may land elsewhere on the remade stitch mesh."""
        before = self.current.sensors
        if not covered or before is None or sensors is None:
            return []
        from handloom.knit.sensor_edits import sensing_changes

        old = {c.name: c for c in before.covers}
        pairs = [(old[c.name], c) for c in sensors.covers if c.name in covered and c.name in old]
        was = before.model_copy(update={"covers": tuple(a for a, _ in pairs)})
        now = sensors.model_copy(update={"covers": tuple(b for _, b in pairs)})
        renamed = [
            f"cover {b.name} now starts at {b.start}" + (f" and ends at {b.end}" if b.end else "")
            for a, b in pairs
            if (a.start, a.end) != (b.start, b.end)
        ]
        changes = sensing_changes((self.assembly, self.shape), (assembly, moved), was,
                                  None, renamed=now)  # fmt: skip
        return renamed + changes

    def apply(self, step: Step) -> Update:
        made = self.preview(step)
        covers_changed = made.snapshot.sensors != self.current.sensors or bool(made.covers)
        self._commit(made.snapshot, step.describe())
        self._assembly = (made.snapshot.design, made.assembly)
        self._shape = (made.snapshot.design, made.snapshot.shape, made.shape)
        said = "; ".join([f"applied {step.describe()}", *made.notes])
        update = Update(said, made.touched, all=made.palm_closed, sensors=covers_changed)
        return self._tell(update)

    # -- shape --------------------------------------------------------------------------------

    def edit_shape(self, edit: Edit, live: str | None = None) -> Update:
        """A named edit or a vertex move; joints are projected, the result checked.

        ``live`` names an edit in progress (a slider or a handle being dragged): while the
        edits in a row carry the same name, each replaces the one before, made from the shape
        the first one started from, and the whole gesture is one step to undo."""
        base_record, base = self.current.shape, self.shape
        going = self._live
        merging = live is not None and going is not None and going[0] == live
        if merging and going is not None and going[1] is self.current:
            base_record, base = going[2], going[3]
        else:
            merging = False
        try:
            moved = apply_edit(self.assembly, base, edit, shape_checked=True)
        except HandloomError as error:
            raise StudioError(str(error)) from error
        edits = (*edits_from_record(base_record), edit)
        record = record_from_shape(self.assembly, moved, edits)
        assembly, old = self.assembly, self.shape.points
        changed = moved_nodes(assembly, moved.points, old)
        snapshot = replace(self.current, shape=record)
        if merging:
            self.current = snapshot
        else:
            self._commit(snapshot, f"shape {edit.op}")
        if live is not None:
            self._live = (live, self.current, base_record, base)
        self._shape = (self.current.design, record, moved)
        names = frozenset(assembly.placed[n].name for n in changed)
        return self._tell(Update(f"shape {edit.op}", names, shape=True))

    def finish_live_edit(self) -> None:
        """End an edit in progress: the next edit is a step of its own."""
        self._live = None

    # -- touch --------------------------------------------------------------------------------

    def add_cover(self, cover: CoverRecord) -> Update:
        from handloom.knit.sensor_edits import add_cover

        sensors = self._checked(lambda: add_cover(self.assembly, self.shape, self.current.sensors,
                                                  cover, self.knit_cache()))  # fmt: skip
        self._commit(replace(self.current, sensors=sensors), f"cover {cover.name}")
        return self._tell(Update(f"added cover {cover.name}", sensors=True))

    def remove_cover(self, name: str) -> Update:
        from handloom.knit.sensor_edits import remove_cover

        if self.current.sensors is None:
            raise StudioError("there are no covers")
        sensors = self._checked(lambda: remove_cover(self.current.sensors, name))  # type: ignore[arg-type]
        self._commit(replace(self.current, sensors=sensors), f"remove cover {name}")
        return self._tell(Update(f"removed cover {name}", sensors=True))

    def toggle_stitch(self, cover: str, course: int, needle: int) -> Update:
        from handloom.knit.sensor_edits import select

        if self.current.sensors is None:
            raise StudioError("there are no covers: add one first")
        sensors = self._checked(
            lambda: select(self.assembly, self.shape, self.current.sensors,  # type: ignore[arg-type]
                           cover, [(course, needle)], toggle=True, cache=self.knit_cache())
        )  # fmt: skip
        self._commit(replace(self.current, sensors=sensors), f"toggle {cover} {course},{needle}")
        return self._tell(Update(f"toggled course {course}, needle {needle} of {cover}",
                                 sensors=True))  # fmt: skip

    # -- history ------------------------------------------------------------------------------

    def undo(self) -> Update:
        if not self.undo_stack:
            raise StudioError("nothing to undo")
        snapshot, what = self.undo_stack.pop()
        self.redo_stack.append((self.current, what))
        return self._restore(snapshot, f"undid {what}")

    def redo(self) -> Update:
        if not self.redo_stack:
            raise StudioError("nothing to redo")
        snapshot, what = self.redo_stack.pop()
        self.undo_stack.append((self.current, what))
        return self._restore(snapshot, f"redid {what}")

    # -- internals ------------------------------------------------------------------------------

    def _checked(self, make: Callable[[], SensorsRecord]) -> SensorsRecord:
        try:
            return make()
        except HandloomError as error:
            raise StudioError(str(error)) from error

    def _commit(self, snapshot: Snapshot, what: str) -> None:
        self.undo_stack.append((self.current, what))
        self.redo_stack.clear()
        self.current = snapshot

    def _restore(self, snapshot: Snapshot, what: str) -> Update:
        self._live = None
        design_changed = snapshot.design is not self.current.design
        shape_changed = snapshot.shape != self.current.shape
        sensors_changed = snapshot.sensors != self.current.sensors
        self.current = snapshot
        return self._tell(Update(what, all=design_changed or shape_changed,
                                 shape=shape_changed, sensors=sensors_changed))  # fmt: skip

    def _tell(self, update: Update) -> Update:
        for listener in list(self.listeners):
            listener(update)
        return update
