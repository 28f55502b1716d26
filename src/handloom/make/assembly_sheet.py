"""The assembly sheet: a Markdown page with pictures of the hand and of every part, the bill of
materials, and the steps to put it together."""

from __future__ import annotations

import math

import trimesh

from handloom.files import write_text_atomic
from handloom.make.hand_model import hand_meshes
from handloom.make.motor_box import box_meshes, box_steps
from handloom.make.package import BuildResult, Progress, SimulationSection
from handloom.make.palm_splits import exploded, piece_holding, split_steps
from handloom.make.render import GREY, YELLOW, Colour, render_png


def write_assembly_sheet(
    result: BuildResult,
    *,
    title: str,
    pictures: bool,
    progress: Progress,
    simulation: SimulationSection | None = None,
) -> None:
    directory = result.directory
    images = directory / "images"
    parts = result.parts.parts + (result.box.parts if result.box else ())
    if pictures:
        images.mkdir(exist_ok=True)
        covers = result.knitting
        wanted = {"hand.png", *(f"{p.name}.png" for p in parts)}
        wanted |= {f"cover-{k.record.name}.png" for k in covers}
        wanted |= {"sensors.png"} if covers else set()
        wanted |= {f"split-{s.part}.png" for s in result.splits}
        wanted |= {"motor-box.png"} if result.box else set()
        for stale in images.glob("*.png"):
            if stale.name not in wanted:
                stale.unlink()
        total = len(parts) + 1 + (len(covers) + 1 if covers else 0)
        progress("rendering pictures", 0, total)
        meshes = [(m, c) for _, m, c in hand_meshes(result.assembly, result.parts)]
        with_box = meshes + [(m, c) for _, m, c in box_meshes(result.box)]
        render_png(with_box, images / "hand.png")
        if result.box:  # the box from above, the palm's wrist cell on it
            render_png(with_box, images / "motor-box.png", view=(60.0, -90.0))
        for i, part in enumerate(parts):
            progress("rendering pictures", i + 1, total)
            render_png([(part.mesh(), YELLOW)], images / f"{part.name}.png", size=(480, 360))
        for split in result.splits:  # how the pieces of a part too large go together
            shown = [(mesh, GREY if pin else YELLOW) for mesh, pin in exploded(split)]
            render_png(shown, images / f"split-{split.part}.png", size=(640, 480))
        if covers:
            from handloom.knit.pattern_png import pattern_png

            render_png(meshes + _sensing_marks(result), images / "sensors.png",
                       view=(20.0, -100.0))  # fmt: skip
            for i, knit in enumerate(covers):
                progress("rendering pictures", len(parts) + 2 + i, total)
                pattern_png(knit, images / f"cover-{knit.record.name}.png")
        progress("rendering pictures", total, total)
    rewrite_assembly_sheet(result, title=title, pictures=pictures, simulation=simulation)


def rewrite_assembly_sheet(
    result: BuildResult, *, title: str, pictures: bool, simulation: SimulationSection | None
) -> None:
    """Write assembly.md again (its pictures as they are), for example with the simulation's
    section once the sim stage has run."""
    text = _sheet(result, title, pictures) + _simulation_section(simulation)
    write_text_atomic(result.directory / "assembly.md", text)


def _simulation_section(simulation: SimulationSection | None) -> str:
    if simulation is None:
        return ""
    lines = ["", "## In simulation", "", simulation.summary]
    for file, caption in simulation.pictures:
        lines += ["", f"![{caption}]({file})"]
    if simulation.motors:
        lines += [
            "",
            "Each motor, turned by the angle below from the pose you tensioned it in, winds in "
            "the cable named; all turned together, they ask every joint to the closing end of "
            "its free range (open loop: a turn is what that cable's routed path loses between "
            "the two poses, over the spool's radius). "
            "Use it to set each servo's goal limits, and check a finger that does not get "
            "there: on the printed hand it is held by the same cables.",
            "",
            "The last column is where the joint got in simulation with every motor closing "
            "at once (the picture above): a joint short of its target there is held back by "
            "another joint's cables.",
            "",
            "| motor | winds in | turn (°) | joint to (°) | in simulation (°) |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| {m.joint} | {m.cable} | {math.degrees(m.turn):+.0f} "
            f"| {math.degrees(m.target):+.0f} | {math.degrees(m.reached):+.0f} |"
            for m in simulation.motors
        ]
    lines += [
        "",
        "The model is `sim/hand.xml` (MuJoCo) and `sim/hand.urdf`; `docs/simulation.md` says "
        "what is in it and how to step it from Python.",
    ]
    return "\n".join(lines) + "\n"


def _sensing_marks(result: BuildResult) -> list[tuple[trimesh.Trimesh, Colour]]:
    """A small red ball on the hand at every sensing point."""
    marks = []
    for knit in result.knitting:
        for i, j in knit.matrix.points:
            stitch = knit.mesh.stitch_at(*knit.matrix.crossing_stitch(i, j))
            assert stitch is not None
            ball = trimesh.creation.icosphere(subdivisions=1, radius=1.6)
            ball.apply_translation(stitch.position + 0.8 * stitch.normal)
            marks.append((ball, (0.85, 0.05, 0.05)))
    return marks


def _cover_section(result: BuildResult, pictures: bool) -> list[str]:
    covers = result.knitting
    if not covers:
        return []
    lines = ["", "## Sensor covers", ""]
    if pictures:
        lines += ["![the sensing points on the hand](images/sensors.png)", ""]
    lines += [
        "Each cover is knitted twice: the rows layer carries the sensing fibre along courses, "
        "the columns layer along wales; laid one on the other, every crossing is a sensing "
        "point. Pull both on, then stitch the open edges closed. `sensor_map.json` maps each "
        "read-out channel pair to its stitch and place on the hand.",
        "",
        "| cover | along | wraps | courses | stitches | rows × columns | sensing points | files |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for k in covers:
        extra = len(k.matrix.unasked)
        points = f"{len(k.matrix.points)}" + (f" ({extra} not asked for)" if extra else "")
        lines.append(
            f"| {k.record.name} | {' '.join(k.pattern.nodes)} | {', '.join(k.record.sides)} "
            f"| {len(k.mesh.courses)} | {k.mesh.loop_count} "
            f"| {len(k.matrix.rows)} × {len(k.matrix.columns)} | {points} "
            f"| `knit/{k.record.name}-rows.dat`, `knit/{k.record.name}-columns.dat` (and `.k`) |"
        )
    if pictures:
        lines.append("")
        lines += [
            f"![flat pattern of {k.record.name}](images/cover-{k.record.name}.png)" for k in covers
        ]
    return lines


def _sheet(result: BuildResult, title: str, pictures: bool) -> str:
    design = result.design_counts()
    lines = [f"# Assembly sheet: {title}", ""]
    if pictures:
        lines += ["![the whole hand](images/hand.png)", ""]
    lines += [
        f"{len(result.parts.parts)} printed parts, {len(result.parts.pins)} pins, "
        f"{sum(1 for j in result.assembly.joints if j.driven)} motors. Components: {design}.",
        "",
    ]
    problems = result.problems
    lines += ["## Checks", ""]
    if problems:
        lines += [f"- **{p}**" for p in problems]
    else:
        lines += [
            "Every part is watertight, consistently wound, one body with positive volume, has "
            "no wall thinner than the minimum and fits the printer laid flat; no two parts "
            "overlap; every cable's way from the wrist to its joint is clear."
        ]
    if result.warnings:
        lines += ["", "Works, but less than designed:", ""]
        lines += [f"- {w}" for w in result.warnings]
    lines += ["", "## Parts to print", ""]
    lines += [
        "| part | file | made of | volume (cm³) | mass (g) | on the bed (mm) |",
        "|---|---|---|---|---|---|",
    ]
    box_parts = result.box.parts if result.box else ()
    for part, report in zip(result.parts.parts + box_parts, result.reports + result.box_reports,
                            strict=True):  # fmt: skip
        size = (
            " × ".join(f"{v:.0f}" for v in report.orientation.size)
            + ("" if report.orientation.on_largest_face else ", on its side")
            if report.orientation
            else "does not fit"
        )
        lines.append(
            f"| {part.name} | `parts/{part.name}.stl` | {' '.join(part.nodes)} "
            f"| {report.volume / 1000:.1f} | {report.volume / 1000 * 1.2:.1f} | {size} |"
        )
    if pictures:
        lines += [""]
        lines += [f"![{p.name}](images/{p.name}.png)" for p in result.parts.parts + box_parts]
    for split in result.splits:
        lines += [
            "",
            f"{split.part} is too large for the printer, so it is printed as "
            f"{len(split.pieces)} pieces ({', '.join(p.name for p in split.pieces)}), cut where "
            "its cells meet and joined by glued dowel pins (the steps say how).",
        ]
        if pictures:
            lines += [
                "",
                f"![the pieces of {split.part}, pulled apart, with their pins in grey]"
                f"(images/split-{split.part}.png)",
            ]
    lines += [
        "",
        "## Bill of materials",
        "",
        "| item | kind | quantity | length (mm) | notes |",
        "|---|---|---|---|---|",
    ]
    for row in result.bom:
        if row.kind == "printed":
            continue
        length = "" if row.length_mm is None else f"{row.length_mm:g}"
        lines.append(f"| {row.item} | {row.kind} | {row.quantity} | {length} | {row.notes} |")
    lines += ["", "The full list, with printed parts, is `bom.csv`.", "", "## Steps", ""]
    steps = [
        "Print every file in `parts/` in Onyx, as laid out in the file (the largest flat face "
        "is on the bed). Ream pin holes to size if the pin is tight."
    ]
    steps += split_steps(result.splits)
    if result.parts.routing.bushings:
        steps.append(
            f"Press the {result.parts.routing.bushings} PTFE bushings into the palm's wall holes."
        )
    for joint in result.assembly.joints:
        parent = piece_holding(result.splits, joint.parent, joint.node)
        child = piece_holding(result.splits, joint.child, joint.node)
        steps.append(
            f"Join {parent} and {child} at {joint.node}: slide the tongue between "
            "the plates and press a dowel pin through."
        )
    for joint in result.assembly.joints:
        if not joint.driven:
            continue
        cables = [c for c in result.parts.routing.cables if c.joint == joint.node]
        route = " → ".join(cables[0].nodes) if cables else ""
        if result.box is None:
            steps.append(
                f"Thread the cable loop of {joint.node} from its motor's spool through {route}, "
                "both ends in their own channels, and knot each end in its anchor hole."
            )
        else:
            steps.append(
                f"Thread the two cables of {joint.node} (bom.csv gives their lengths) from the "
                f"wrist's cable hole through {route}, each in its own channel, and knot each in "
                "its anchor hole at the joint; their other ends go to the motor box's spool."
            )
    if result.box is not None:
        steps += box_steps(result.box, pictures)
    else:
        steps.append(
            "Slide each motor down its track until its cable is tight (about 20-30 N), then "
            "tighten the motor."
        )
    if result.knitting:
        steps.append(
            "Knit both layers of each cover (`knit/*.dat` on the SWG091N2, or `knit/*.k` through "
            "another knitout back end), wire each fibre's end at its exit to the read-out board "
            "(channels in `sensor_map.json`), lay the columns layer under the rows layer, pull "
            "them on and stitch the open edges closed."
        )
    lines += [f"{i}. {s}" for i, s in enumerate(steps, 1)]
    lines += _cover_section(result, pictures)
    return "\n".join(lines) + "\n"


__all__ = ["GREY", "rewrite_assembly_sheet", "write_assembly_sheet"]
