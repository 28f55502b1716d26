"""The ``build`` and ``model`` commands: fabrication files from a design."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Annotated

import trimesh
import typer
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)
from rich.text import Text

from handloom.cli.app import consoles, counted, fail
from handloom.design_file import load_design
from handloom.errors import HandloomError
from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
from handloom.parts.motor_specs import DEFAULT_FLANGE, FLANGES


def register(app: typer.Typer) -> None:
    @app.command("build")
    def build_command(
        path: Annotated[Path, typer.Argument(help="The design file (JSON).", show_default=False)],
        output: Annotated[Path, typer.Option("-o", "--output", help="The folder to write into.")],
        printer: Annotated[
            str, typer.Option(help=f"Printer profile: {', '.join(PRINTERS)}.")
        ] = DEFAULT_PRINTER,
        slice_: Annotated[
            bool,
            typer.Option(
                "--slice", help="Slice each part with PrusaSlicer for print time and material."
            ),
        ] = False,
        pictures: Annotated[
            bool,
            typer.Option("--pictures/--no-pictures", help="Render the assembly sheet's pictures."),
        ] = True,
        as_json: Annotated[
            bool, typer.Option("--json", help="Print the build report as JSON.")
        ] = False,
        check_knitting: Annotated[
            bool,
            typer.Option(
                "--check-knitting/--no-check-knitting",
                help="Run every knitting program on the virtual knitting machine.",
            ),
        ] = True,
        flange: Annotated[
            str,
            typer.Option(
                help="The arm flange the motor box mounts on: "
                f"{', '.join(FLANGES)}; 'none' builds no motor box."
            ),
        ] = DEFAULT_FLANGE,
        sim: Annotated[
            bool,
            typer.Option("--sim/--no-sim", help="Write the simulation model into sim/."),
        ] = True,
    ) -> None:
        """Build a complete design: parts/*.stl, hand.glb, bom.csv, assembly.md, report.json;
        with sensor covers, knit/*.k, knit/*.dat, knit/*.svg and sensor_map.json."""
        from handloom.files import staged_folder
        from handloom.make.build import build
        from handloom.make.package import check_package_folder

        out, err = consoles()
        try:
            check_package_folder(output, path)
        except HandloomError as error:
            fail(str(error))
        if printer not in PRINTERS:
            fail(f"unknown printer '{printer}': choose one of {', '.join(PRINTERS)}")
        if flange != "none" and flange not in FLANGES:
            fail(f"unknown flange '{flange}': choose one of {', '.join(FLANGES)} or none")
        try:
            design, record = load_design(path)
            from handloom.parts.assembly import assemble
            from handloom.shape.record import shape_from_record

            shape = (
                shape_from_record(assemble(design), record.shape, str(path))
                if record.shape
                else None
            )
        except HandloomError as error:
            fail(str(error))
        columns = (
            TextColumn("{task.description:<20}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
        )
        tasks: dict[str, TaskID] = {}
        try:
            with Progress(*columns, console=err, transient=False, disable=as_json) as bar:

                def tell(what: str, done: int, total: int) -> None:
                    if what not in tasks:
                        tasks[what] = bar.add_task(what, total=total)
                    bar.update(tasks[what], completed=done, total=total)

                # Built whole beside the folder and swapped in at the end: a build that fails
                # (or is stopped) leaves the folder as it was.
                with staged_folder(output) as staging:
                    result = build(
                        design,
                        staging,
                        printer=PRINTERS[printer],
                        slice_parts=slice_,
                        pictures=pictures,
                        title=path.stem,
                        progress=tell,
                        shape=shape,
                        sensors=record.sensors,
                        check_knitting=check_knitting,
                        flange=None if flange == "none" else flange,
                    )
                    model = None
                    if sim:
                        from handloom.cli.sim import default_cache
                        from handloom.sim.in_build import write_build_sim

                        model = write_build_sim(
                            result,
                            shape,
                            record.sensors,
                            title=path.stem,
                            pictures=pictures,
                            cache=default_cache(),
                            progress=tell,
                        )
                result = replace(result, directory=output)
        except HandloomError as error:
            fail(str(error))
        except OSError as error:
            fail(f"{error.filename or output}: cannot write: {error.strerror}")
        if as_json:
            out.print(json.dumps(json.loads((output / "report.json").read_text()), indent=2))
        else:
            out.print(
                f"{len(result.parts.parts)} parts, {len(result.parts.pins)} pins, "
                f"{sum(1 for j in result.assembly.joints if j.driven)} motors → {output}/"
            )
            out.print("  parts/*.stl  hand.glb  bom.csv  assembly.md  report.json")
            if result.box is not None:
                out.print(
                    f"motor box: {counted(len(result.box.parts), 'part')}, "
                    f"mounting on: {result.box.flange.name}"
                )
            if result.knitting:
                points = sum(len(k.matrix.points) for k in result.knitting)
                checked = "run on the virtual machine" if check_knitting else "not run"
                out.print(
                    f"{len(result.knitting)} sensor cover(s), {points} sensing points ({checked})"
                )
                out.print("  knit/*.k  knit/*.dat  knit/*.svg  sensor_map.json")
            if model is not None:
                from handloom.cli.sim import summary

                out.print(f"simulation: {summary(model)}")
                drawn = (
                    "  sim/hand.png  sim/closed.png"
                    if pictures and model.motors
                    else ("  sim/hand.png" if pictures else "")
                )
                out.print("  sim/hand.xml  sim/hand.urdf  sim/meshes/*.stl" + drawn)
        for warning in result.warnings:
            err.print(Text.assemble(("warning:", "bold yellow"), " ", warning))
        if result.problems:
            for problem in result.problems:
                err.print(Text.assemble(("check failed:", "bold red"), " ", problem))
            raise typer.Exit(1)

    @app.command("model")
    def model_command(
        path: Annotated[Path, typer.Argument(help="The design file (JSON).", show_default=False)],
        output: Annotated[
            Path,
            typer.Option("-o", "--output", help="The 3D file to write (.glb, .stl, .obj, .ply)."),
        ],
        picture: Annotated[
            Path | None, typer.Option("--png", help="Also render a picture (PNG).")
        ] = None,
        cage: Annotated[
            bool, typer.Option("--cage", help="Add the cage (translucent blue).")
        ] = False,
        knit: Annotated[
            bool, typer.Option("--knit", help="Add the knitting mesh (translucent red).")
        ] = False,
        covers: Annotated[
            bool,
            typer.Option("--covers", help="Add the sensor covers' stitches (sensing points red)."),
        ] = False,
    ) -> None:
        """Write a viewable 3D model of any design, partial or complete (non-terminals green)."""
        from handloom.files import write_bytes_atomic
        from handloom.make.hand_model import hand_meshes, hand_scene
        from handloom.make.render import render_png
        from handloom.parts.assembly import assemble

        out = consoles()[0]
        kind = output.suffix.lower().lstrip(".")
        if kind not in ("glb", "stl", "obj", "ply"):
            fail(f"{output}: write a .glb, .stl, .obj or .ply file")
        try:
            from handloom.shape.record import shape_from_record

            design, record = load_design(path)
            assembly = assemble(design)
            shape = shape_from_record(assembly, record.shape, str(path)) if record.shape else None
            scene = hand_scene(assembly, cage=cage, knit=knit, shape=shape)
            if covers:
                from handloom.knit.cover_model import cover_trimesh
                from handloom.knit.programs import knit_covers

                for cover in knit_covers(assembly, shape, record.sensors):
                    name = f"cover {cover.record.name}"
                    scene.add_geometry(cover_trimesh(cover), node_name=name, geom_name=name)
            if kind in ("glb", "obj"):
                data = scene.export(file_type=kind)
            else:
                data = trimesh.util.concatenate(list(scene.dump())).export(None, file_type=kind)
            write_bytes_atomic(output, data if isinstance(data, bytes) else str(data).encode())
            if picture is not None:
                render_png([(m, c) for _, m, c in hand_meshes(assembly, shape=shape)], picture)
        except HandloomError as error:
            fail(str(error))
        except OSError as error:
            fail(f"{error.filename or output}: cannot write: {error.strerror}")
        state = (
            "complete" if design.complete else f"partial: {', '.join(design.open_symbols())} open"
        )
        out.print(f"{len(assembly.placed)} components ({state}) → {output}")
