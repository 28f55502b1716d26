"""Edits of a design's sensor section: pure functions from one SensorsRecord to the next.

Every edit is checked the way a build would use it (each cover laid out, its stitch mesh made,
its sensing matrix realised, all covers fitted to the read-out) before it is returned, so a
refused edit raises with the reason and the caller keeps the old record.
"""

from __future__ import annotations

from handloom.design_file import CoverRecord, ReadoutRecord, SensorsRecord
from handloom.knit.cover import CoverError, knit_points
from handloom.knit.programs import CoverKnit, KnitCache, cover_mesh, knit_covers
from handloom.knit.sensor_map import check_readout
from handloom.knit.sensor_selection import grid_selection
from handloom.parts.assembly import Assembly
from handloom.shape.control_points import Shape

Stitch = tuple[int, int]


def _find(sensors: SensorsRecord, name: str) -> int:
    for i, cover in enumerate(sensors.covers):
        if cover.name.lower() == name.lower():
            return i
    known = ", ".join(c.name for c in sensors.covers) or "none yet"
    raise CoverError(f"there is no cover {name} (covers: {known})")


def _replace(sensors: SensorsRecord, index: int, cover: CoverRecord) -> SensorsRecord:
    covers = list(sensors.covers)
    covers[index] = cover
    return sensors.model_copy(update={"covers": tuple(covers)})


def checked(
    assembly: Assembly,
    shape: Shape | None,
    sensors: SensorsRecord,
    only: str | None = None,
    cache: KnitCache | None = None,
) -> list[CoverKnit]:
    """Every cover made as a build makes it; raises if one cannot be. With ``only``, just that
    cover must be made (others that no longer fit the design are left for their own edits), and
    the read-out must hold it with every cover that can be made."""
    if only is None:
        covers = knit_covers(assembly, shape, sensors, cache=cache)
    else:
        covers = []
        for cover in sensors.covers:
            single = sensors.model_copy(update={"covers": (cover,)})
            try:
                covers += knit_covers(assembly, shape, single, cache=cache)
            except CoverError:
                if cover.name.lower() == only.lower():
                    raise
    check_readout(covers, sensors.readout)  # the read-out must hold them all
    return covers


def sensing_changes(
    before: tuple[Assembly, Shape | None],
    after: tuple[Assembly, Shape | None],
    sensors: SensorsRecord | None,
    path: str | None = "DESIGN",
    renamed: SensorsRecord | None = None,
) -> list[str]:
    """What a change of shape or derivation did to the sensing stitches: covers that can no
    longer be made, and stitches that now lie on another component or side (they are stored by
    course and needle, so they move with the stitch mesh). ``renamed``: the same covers, in the
    same order, as the changed design names their parts (a rule may relabel them)."""
    if sensors is None:
        return []
    notes = []
    later = renamed.covers if renamed is not None else sensors.covers
    for cover, now in zip(sensors.covers, later, strict=True):
        single = sensors.model_copy(update={"covers": (cover,)})
        try:
            old = knit_covers(*before, single)[0]
        except CoverError:
            continue  # it was broken before: nothing new to say
        try:
            new = knit_covers(*after, single.model_copy(update={"covers": (now,)}))[0]
        except CoverError as error:
            notes.append(f"{error}; choose its sensing stitches again")
            continue
        moved = 0
        for course, needle in cover.sensing:
            a, b = old.mesh.stitch_at(course, needle), new.mesh.stitch_at(course, needle)
            if a is None or b is None or (a.node, a.side) != (b.node, b.side):
                moved += 1
        if moved:
            check = f"; check them with `handloom sensors {path} show`" if path else ""
            notes.append(
                f"cover {cover.name}: {moved} of its {len(cover.sensing)} sensing stitches now "
                f"lie on another part of the hand (they follow the stitch mesh){check}"
            )
    return notes


def add_cover(
    assembly: Assembly,
    shape: Shape | None,
    sensors: SensorsRecord | None,
    cover: CoverRecord,
    cache: KnitCache | None = None,
) -> SensorsRecord:
    """``sensors`` with ``cover`` added, checked as a build makes it (``cache``: covers made
    before for this same assembly and shape, as :func:`knit_covers` keeps them)."""
    sensors = sensors or SensorsRecord()
    design = assembly.design
    named = {  # the parts as the design names them (a bare number, or any case, is accepted)
        "start": design.node(cover.start).name if cover.start else None,
        "end": design.node(cover.end).name if cover.end else None,
        "palm": tuple(design.node(cell).name for cell in cover.palm),
    }
    cover = cover.model_copy(update=named)
    if any(c.name.lower() == cover.name.lower() for c in sensors.covers):
        raise CoverError(f"there is a cover {cover.name} already: remove it or pick another name")
    updated = sensors.model_copy(update={"covers": (*sensors.covers, cover)})
    checked(assembly, shape, updated, only=cover.name, cache=cache)
    return updated


def remove_cover(sensors: SensorsRecord, name: str) -> SensorsRecord:
    index = _find(sensors, name)
    covers = sensors.covers[:index] + sensors.covers[index + 1 :]
    return sensors.model_copy(update={"covers": covers})


def select(
    assembly: Assembly,
    shape: Shape | None,
    sensors: SensorsRecord,
    name: str,
    stitches: list[Stitch],
    toggle: bool = False,
    cache: KnitCache | None = None,
) -> SensorsRecord:
    """Add ``stitches`` to the cover's sensing points (with ``toggle``, a chosen one is dropped
    instead); ``cache`` as for :func:`add_cover`."""
    index = _find(sensors, name)
    cover = sensors.covers[index]
    chosen = list(cover.sensing)
    for stitch in stitches:
        if stitch in chosen:
            if toggle:
                chosen.remove(stitch)
        else:
            chosen.append(stitch)
    updated = _replace(sensors, index, cover.model_copy(update={"sensing": tuple(sorted(chosen))}))
    checked(assembly, shape, updated, only=name, cache=cache)
    return updated


def deselect(sensors: SensorsRecord, name: str, stitches: list[Stitch] | None) -> SensorsRecord:
    """Drop ``stitches`` (all of them, with None) from the cover's sensing points."""
    index = _find(sensors, name)
    cover = sensors.covers[index]
    if stitches is None:
        kept: tuple[Stitch, ...] = ()
    else:
        missing = [s for s in stitches if s not in cover.sensing]
        if missing:
            raise CoverError(
                f"cover {name}: course {missing[0][0]}, needle {missing[0][1]} is not a sensing "
                "point"
            )
        kept = tuple(s for s in cover.sensing if s not in stitches)
    return _replace(sensors, index, cover.model_copy(update={"sensing": kept}))


def grid(
    assembly: Assembly,
    shape: Shape | None,
    sensors: SensorsRecord,
    name: str,
    rows: int,
    columns: int,
    side: str,
    on: tuple[str, ...],
) -> list[Stitch]:
    """The stitches of an even rows × columns grid on one side of a cover."""
    cover = sensors.covers[_find(sensors, name)]
    mesh = cover_mesh(assembly, knit_points(assembly, shape), cover)
    return grid_selection(mesh, rows, columns, side, on)


def set_readout(
    assembly: Assembly, shape: Shape | None, sensors: SensorsRecord | None, rows: int, columns: int
) -> SensorsRecord:
    sensors = sensors or SensorsRecord()
    updated = sensors.model_copy(update={"readout": ReadoutRecord(rows=rows, columns=columns)})
    checked(assembly, shape, updated)
    return updated
