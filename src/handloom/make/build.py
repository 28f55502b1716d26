"""Design → fabrication package: printed parts, the whole hand, the bill of materials, the
assembly sheet, and a report of every check. The CLI's ``build`` is a thin shell over
:func:`build`."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from handloom.design_file import SensorsRecord
from handloom.errors import HandloomError
from handloom.files import write_bytes_atomic, write_text_atomic
from handloom.grammar.design import Design
from handloom.knit.programs import LAYERS, CoverKnit, check_all_on_machine, knit_covers
from handloom.knit.virtual_machine import MachineRun
from handloom.make.assembly_sheet import write_assembly_sheet
from handloom.make.bom import BomRow, cable_rows, to_csv
from handloom.make.hand_model import hand_scene
from handloom.make.identical_parts import group_identical
from handloom.make.motor_box import (
    MotorBox,
    box_meshes,
    box_problems,
    box_report,
    box_rows,
    motor_box,
)
from handloom.make.package import BuildResult, Progress
from handloom.make.palm_splits import piece_holding, split_oversized, split_report, split_rows
from handloom.make.slicer import SliceEstimate, slice_part
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.box_limits import require_a_motor_box
from handloom.parts.cable_checks import blocked_cables
from handloom.parts.checks import PartReport, check_part, intersections
from handloom.parts.collisions import cage_collisions
from handloom.parts.dimensions import DEFAULT_PRINTER, DIMENSIONS, PRINTERS, Printer
from handloom.parts.joint_ranges import free_ranges
from handloom.parts.motor_specs import DEFAULT_FLANGE, SERVO, flange_named
from handloom.parts.print_parts import PartsResult, PrintPart, StockPin, print_parts, to_trimesh
from handloom.shape.control_points import Shape
from handloom.shape.deformed_parts import deform_parts


class IncompleteDesign(HandloomError):
    """Only a complete design (no non-terminal left) builds into parts."""


def require_complete(design: Design) -> None:
    if not design.complete:
        open_ = design.open_symbols()
        raise IncompleteDesign(
            f"the design is not complete: {len(open_)} non-terminal(s) left: {', '.join(open_)}. "
            "Apply rules until none is left (`handloom rules DESIGN` lists what applies), or "
            "write a viewable model of it with `handloom model DESIGN -o hand.glb`."
        )


def shaped_parts(
    design: Design, shape: Shape | None = None, progress: Progress | None = None
) -> tuple[Assembly, PartsResult, PartsResult]:
    """The assembly, its printed parts at rest, and its parts, pins and cables through the cage
    map when ``shape`` moved anything (else the same parts): what a build makes before it splits,
    checks or writes, for every later stage."""
    require_complete(design)
    tell = progress or (lambda what, done, total: None)
    tell("assembling", 0, 1)
    assembly = assemble(design)
    rest = parts = print_parts(assembly)
    if shape is not None and shape.moved(assembly):
        tell("deforming", 0, 1)
        parts, joints = deform_parts(assembly, parts, shape)
        assembly = replace(assembly, joints=joints)
        tell("deforming", 1, 1)
    tell("assembling", 1, 1)
    return assembly, rest, parts


def ranges_beside_box(
    assembly: Assembly, parts: PartsResult, box: MotorBox | None
) -> dict[str, tuple[float, float]]:
    """Each joint's free range with the hand's motor box in place: a finger that would swing
    into the box (a tier behind the palm, the box under the wrist) stops short of it."""
    return free_ranges(assembly, parts, [p.solid for p in box.parts] if box else ())


def hand_ranges(assembly: Assembly, parts: PartsResult) -> dict[str, tuple[float, float]]:
    """The free ranges a build on the default printer and flange gives (``ranges_beside_box``),
    for a simulation made without a build. A hand no box can drive (``require_a_motor_box``
    refuses it wherever a box is needed) gets the ranges of its parts alone."""
    try:
        box = motor_box(assembly, parts, flange_named(DEFAULT_FLANGE), PRINTERS[DEFAULT_PRINTER])
    except HandloomError:
        box = None
    return ranges_beside_box(assembly, parts, box)


def build(
    design: Design,
    directory: Path,
    *,
    printer: Printer | None = None,
    slice_parts: bool = False,
    pictures: bool = True,
    title: str = "hand",
    progress: Progress | None = None,
    shape: Shape | None = None,
    sensors: SensorsRecord | None = None,
    check_knitting: bool = True,
    flange: str | None = DEFAULT_FLANGE,
) -> BuildResult:
    """Build the fabrication package of a complete design into ``directory``; with ``shape``,
    every part, pin, cable and joint goes through the cage map first; with ``sensors``, each
    cover's knitting programs (run on the virtual machine unless ``check_knitting`` is off), its
    pattern and the sensor map are written too. ``flange`` names the arm flange the motor box
    mounts on (``parts/motor_specs.FLANGES``); None builds the hand without its motor box."""
    require_complete(design)
    if flange is not None:  # refused before anything is built, as `task run` refuses it
        require_a_motor_box(design, "the design")
    printer = printer or PRINTERS[DEFAULT_PRINTER]
    tell = progress or (lambda what, done, total: None)
    directory = Path(directory)
    assembly, rest, parts = shaped_parts(design, shape, tell)
    split = split_oversized(assembly, rest, parts, printer, shape)  # what does not fit
    whole, parts = parts, split.parts  # a joint's range is what its whole bodies allow
    covers = knit_covers(assembly, shape, sensors, title=title)  # bad covers fail before writing
    box = motor_box(assembly, parts, flange_named(flange), printer) if flange is not None else None

    reports = []
    for i, part in enumerate(parts.parts):
        tell("checking parts", i, len(parts.parts))
        reports.append(check_part(part.name, part.solid, part.mesh(), printer))
    tell("checking parts", len(parts.parts), len(parts.parts))
    solids = {p.name: p.solid for p in parts.parts} | {
        f"pin {q.joint}": q.solid for q in parts.pins
    }
    solids |= {
        f"split pin {i} {'|'.join(q.between)}": q.solid
        for i, q in enumerate((q for s in split.splits for q in s.pins), 1)
    }
    tell("checking fit", 0, 1)
    overlaps = tuple(intersections(solids))
    blocked = tuple(blocked_cables(parts.routing.cables, solids))
    collisions = tuple(cage_collisions(assembly, points=shape.points if shape else None))
    ranges = ranges_beside_box(assembly, whole, box)
    box_reports = []
    box_found: list[str] = []
    if box is not None:
        for part in box.parts:
            box_reports.append(check_part(part.name, part.solid, part.mesh(), printer))
        box_found = box_problems(box, {p.name: p.solid for p in parts.parts})
    tell("checking fit", 1, 1)
    written = list(parts.parts) + (list(box.parts) if box else [])
    written_reports = reports + box_reports

    parts_dir = directory / "parts"
    parts_dir.mkdir(parents=True, exist_ok=True)
    for stale in parts_dir.glob("*.stl"):
        if stale.stem not in {p.name for p in written}:
            stale.unlink()
    for i, (part, report) in enumerate(zip(written, written_reports, strict=True)):
        tell("writing parts", i, len(written))
        mesh = part.mesh()
        if report.orientation is not None:
            mesh.apply_transform(report.orientation.transform)
        stl = mesh.export(file_type="stl")
        assert isinstance(stl, bytes)
        write_bytes_atomic(parts_dir / f"{part.name}.stl", stl)
    tell("writing parts", len(written), len(written))
    joining = [q.solid for s in split.splits for q in s.pins]
    glb = hand_scene(assembly, parts, stock=joining, extra=box_meshes(box)).export(file_type="glb")
    assert isinstance(glb, bytes)
    write_bytes_atomic(directory / "hand.glb", glb)

    slices: dict[str, SliceEstimate] = {}
    if slice_parts:
        gcode_dir = directory / "gcode"
        gcode_dir.mkdir(exist_ok=True)
        for i, part in enumerate(written):
            tell("slicing", i, len(written))
            slices[part.name] = slice_part(
                parts_dir / f"{part.name}.stl",
                gcode_dir / f"{part.name}.gcode",
                bed=printer.build_volume,
            )
        tell("slicing", len(written), len(written))

    knit_problems, runs = _write_knitting(
        directory, assembly, covers, sensors, check_knitting, tell, shape
    )
    in_box = {(c.joint, c.side): c.length for c in box.cables} if box is not None else None
    bom = tuple(_bom(parts, reports, slices, design, in_box)) + tuple(split_rows(split.splits))
    if box is not None:
        bom += tuple(printed_rows(list(box.parts), box_reports, slices)) + tuple(box_rows(box))
    bom += tuple(_cover_rows(covers))
    write_text_atomic(directory / "bom.csv", to_csv(list(bom)))
    result = BuildResult(
        directory,
        assembly,
        parts,
        tuple(reports),
        overlaps,
        blocked,
        collisions,
        ranges,
        bom,
        slices,
        tuple(covers),
        tuple(knit_problems),
        runs,
        split.splits,
        split.problems,
        box,
        tuple(box_reports),
        tuple(box_found),
    )
    write_text_atomic(
        directory / "report.json", json.dumps(_report(result, printer), indent=2) + "\n"
    )
    write_assembly_sheet(result, title=title, pictures=pictures, progress=tell)
    return result


def _write_knitting(
    directory: Path,
    assembly: Assembly,
    covers: list[CoverKnit],
    sensors: SensorsRecord | None,
    check: bool,
    tell: Progress,
    shape: Shape | None = None,
) -> tuple[list[str], dict[str, dict[str, MachineRun]]]:
    """knit/*.k, *.dat and *.svg for every cover, and sensor_map.json; each program run on the
    virtual machine. Returns the programs the machine refused, and what it made of the rest."""
    from handloom.knit.pattern_svg import pattern_svg
    from handloom.knit.sensor_map import sensor_map

    knit_dir = directory / "knit"
    problems: list[str] = []
    runs: dict[str, dict[str, MachineRun]] = {}
    stems = {k.file_stem(layer) for k in covers for layer in LAYERS} | {
        k.record.name for k in covers
    }
    if knit_dir.is_dir():
        for stale in knit_dir.iterdir():
            if stale.suffix in (".k", ".dat", ".svg") and stale.stem not in stems:
                stale.unlink()
    if not covers:
        (directory / "sensor_map.json").unlink(missing_ok=True)
        return problems, runs
    knit_dir.mkdir(parents=True, exist_ok=True)
    for i, knit in enumerate(covers):
        tell("knitting covers", i, len(covers))
        for layer in LAYERS:
            write_text_atomic(knit_dir / f"{knit.file_stem(layer)}.k", knit.programs[layer])
            write_bytes_atomic(knit_dir / f"{knit.file_stem(layer)}.dat", knit.dat[layer])
        write_text_atomic(knit_dir / f"{knit.record.name}.svg", pattern_svg(knit))
    tell("knitting covers", len(covers), len(covers))
    if check:
        total = 2 * len(covers)
        tell("knitting machine", 0, total)
        outcomes = check_all_on_machine(
            covers, progress=lambda d, t: tell("knitting machine", d, t)
        )
        for name, outcome in outcomes.items():
            if isinstance(outcome, HandloomError):
                problems.append(f"knitting: {outcome}")
            else:
                runs[name] = {str(layer): run for layer, run in outcome.items()}
    assert sensors is not None
    mapping = sensor_map(assembly, covers, sensors.readout, shape)
    write_text_atomic(directory / "sensor_map.json", json.dumps(mapping, indent=1) + "\n")
    return problems, runs


def _cover_rows(covers: list[CoverKnit]) -> list[BomRow]:
    return [
        BomRow(
            f"sensor cover {k.record.name}",
            "knitted",
            1,
            file=f"knit/{k.file_stem('rows')}.dat; knit/{k.file_stem('columns')}.dat",
            notes=(
                f"two layers, {len(k.mesh.courses)} courses, {k.mesh.loop_count} stitches each; "
                + (
                    f"{len(k.matrix.rows)} rows × {len(k.matrix.columns)} columns of sensing "
                    f"fibre, {len(k.matrix.points)} sensing points"
                    if k.matrix.points
                    else "plain: no sensing stitches, so no sensing fibre and nothing to wire"
                )
            ),
        )
        for k in covers
    ]


def printed_rows(
    parts: list[PrintPart], reports: list[PartReport], slices: dict[str, SliceEstimate]
) -> list[BomRow]:
    """One row per distinct printed shape, counted."""
    density = DIMENSIONS.onyx_density / 1000.0  # g/mm³
    rows = []
    for group in group_identical([p.mesh() for p in parts]):
        part, report = parts[group[0]], reports[group[0]]
        sliced = slices.get(part.name)
        size = report.orientation.size if report.orientation else None
        by_slicer = sliced is not None and sliced.filament_g is not None
        pose = (
            "laid flat"
            if report.orientation is None or report.orientation.on_largest_face
            else ("stood on a smaller face (flat it does not fit the printer)")
        )
        notes = [f"{pose} {size[0]:.0f} × {size[1]:.0f} × {size[2]:.0f} mm" if size else ""]
        notes.append("mass from the slicer" if by_slicer else "mass from volume, Onyx 1.2 g/cm³")
        if len(group) > 1:
            same = ", ".join(parts[i].name for i in group)
            notes.append(f"one shape for {same}: print this file {len(group)} times")
        notes.append("components: " + " ".join(part.nodes))
        rows.append(
            BomRow(
                item=part.name,
                kind="printed",
                quantity=len(group),
                volume_mm3=round(report.volume, 1),
                mass_g=round(sliced.filament_g, 2)
                if sliced is not None and sliced.filament_g is not None
                else round(report.volume * density, 2),
                print_time_min=sliced.minutes if sliced else None,
                file=f"parts/{part.name}.stl",
                notes="; ".join(n for n in notes if n),
            )
        )
    return rows


def _bom(
    parts: PartsResult,
    reports: list[PartReport],
    slices: dict[str, SliceEstimate],
    design: Design,
    in_box: dict[tuple[str, str], float] | None = None,
) -> list[BomRow]:
    rows = printed_rows(list(parts.parts), reports, slices)
    by_size: dict[tuple[float, float], list[str]] = {}
    for pin in parts.pins:
        by_size.setdefault(_pin_size(pin), []).append(pin.joint)
    for (diameter, length), joints in sorted(by_size.items()):
        scaled = not np.isclose(diameter, DIMENSIONS.pin_diameter, atol=0.05)
        rows.append(
            BomRow(
                item=f"dowel pin ISO 2338 {diameter:g} m6 × {length:g} mm, steel",
                kind="pin",
                quantity=len(joints),
                length_mm=length,
                notes=(
                    "its joint was scaled: ream the holes to the nearest stock size; "
                    if scaled
                    else ""
                )
                + "joints: "
                + " ".join(joints),
            )
        )
    if parts.routing.bushings:
        rows.append(
            BomRow(
                item=f"PTFE bushing {DIMENSIONS.bushing_hole:g} mm outside, 4 mm inside",
                kind="bushing",
                quantity=parts.routing.bushings,
                notes="one in each palm wall hole a cable passes",
            )
        )
    driven = [j for j in design.joints() if j.driven]
    if driven:
        rows.append(
            BomRow(
                item=f"{SERVO.name} servo",
                kind="motor",
                quantity=len(driven),
                mass_g=SERVO.mass_g,
                notes="one per driven joint, each on a printed 20 mm spool in the motor box: "
                + " ".join(j.node for j in driven),
            )
        )
    rows.extend(cable_rows(parts.routing.cables, in_box))
    return rows


def _pin_size(pin: StockPin) -> tuple[float, float]:
    """A pin's (diameter, length) as built, to 0.1 and 1 mm: a scaled joint scales its pin."""
    extents = np.sort(to_trimesh(pin.solid).bounding_box_oriented.primitive.extents)
    return round(float(extents[:2].mean()), 1), float(round(float(extents[2])))


def _report(result: BuildResult, printer: Printer) -> dict[str, object]:
    return {
        "printer": {"name": printer.name, "build_volume_mm": list(printer.build_volume)},
        "parts": [
            {
                "name": r.name,
                "watertight": r.watertight,
                "winding_consistent": r.winding_consistent,
                "volume_mm3": round(r.volume, 1),
                "bodies": r.bodies,
                "sealed_voids_mm3": [round(v, 1) for v in r.voids],
                "min_wall_mm": round(r.min_wall, 3),
                "print_size_mm": [round(v, 1) for v in r.orientation.size]
                if r.orientation
                else None,
                "problems": r.problems,
            }
            for r in (*result.reports, *result.box_reports)
        ],
        # Only a build that split a part says so: the report of one that did not stays as it was.
        **({"splits": split_report(result.splits)} if result.splits else {}),
        **({"motor_box": box_report(result.box)} if result.box is not None else {}),
        "joints": [
            {
                "node": j.node,
                "type": j.type,
                "parent": piece_holding(result.splits, j.parent, j.node),
                "child": j.child,
                "origin_mm": np.round(j.origin, 3).tolist(),
                "axis": np.round(j.axis, 6).tolist(),
                "range_deg": list(j.range),
                "free_range_deg": list(result.free_ranges.get(j.node, j.range)),
                "driven": j.driven,
            }
            for j in result.assembly.joints
        ],
        "cables": [
            {
                "joint": c.joint,
                "side": c.side,
                "routed_mm": round(c.length, 1),
                "through": list(c.nodes),
            }
            for c in result.parts.routing.cables
        ],
        "collisions": [{"a": a, "b": b, "volume_mm3": v} for a, b, v in result.collisions],
        "overlaps": [{"a": a, "b": b, "volume_mm3": v} for a, b, v in result.overlaps],
        "blocked_cables": [
            {"joint": j, "side": s, "part": p, "volume_mm3": v} for j, s, p, v in result.blocked
        ],
        "knitting": [
            _knit_report(k, result.machine_runs.get(k.record.name)) for k in result.knitting
        ],
        "problems": result.problems,
        "warnings": result.warnings,
    }


def _knit_report(knit: CoverKnit, runs: dict[str, MachineRun] | None) -> dict[str, object]:
    counts = knit.mesh.counts()
    return {
        "cover": knit.record.name,
        "nodes": list(knit.pattern.nodes),
        "sides": list(knit.record.sides),
        "courses": len(knit.mesh.courses),
        "stitches": knit.mesh.loop_count,
        "faces": counts,
        "rows": len(knit.matrix.rows),
        "columns": len(knit.matrix.columns),
        "sensing_points": len(knit.matrix.points),
        "unasked_points": len(knit.matrix.unasked),
        "virtual_machine": None
        if runs is None
        else {
            layer: {"yarn_loops": r.yarn_loops, "loops_by_carrier": r.loops_by_carrier}
            for layer, r in runs.items()
        },
    }
