"""The ``sim`` commands: a design's simulation model (MJCF and URDF) written alone."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from handloom.cli.app import DesignArg, consoles, fail
from handloom.errors import HandloomError

sim_app = typer.Typer(
    help="Simulation: a design as a MuJoCo model (MJCF) and URDF.", no_args_is_help=True
)


def default_cache() -> Path:
    from handloom.sim.collision import default_cache as library_default  # loaded when used

    return library_default()


@sim_app.command("export")
def export_command(
    path: DesignArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="The folder to write into.")],
    cache: Annotated[
        Path | None,
        typer.Option(
            help="Where convex pieces are kept between runs [~/.cache/handloom/collision]."
        ),
    ] = None,
    no_cache: Annotated[
        bool, typer.Option("--no-cache", help="Compute every convex piece again.")
    ] = False,
    picture: Annotated[
        Path | None, typer.Option("--png", help="Also draw the model at rest (offscreen).")
    ] = None,
) -> None:
    """Write DIR/hand.xml (MuJoCo), DIR/hand.urdf and DIR/meshes/*.stl for a complete design;
    on any error nothing is written."""
    from handloom.design_file import load_design
    from handloom.parts.assembly import assemble
    from handloom.shape.record import shape_from_record
    from handloom.sim.export import write_sim
    from handloom.sim.from_design import design_sim_model

    out, _ = consoles()
    if output.exists() and not output.is_dir():
        fail(f"{output}: exists and is not a folder")
    try:
        design, record = load_design(path)
        shape = (
            shape_from_record(assemble(design), record.shape, str(path)) if record.shape else None
        )
        model = design_sim_model(
            design,
            shape,
            record.sensors,
            title=path.stem,
            cache=None if no_cache else (cache or default_cache()),
        )
        written = write_sim(model, output)
        if picture is not None:
            from handloom.sim.render import render_png

            render_png(written, picture)
    except HandloomError as error:
        fail(str(error))
    except OSError as error:
        fail(f"{error.filename or output}: cannot write: {error.strerror}")
    out.print(summary(model) + f" → {written.parent}/")
    out.print("  hand.xml  hand.urdf  meshes/*.stl")


def summary(model: object) -> str:
    from handloom.sim.model import SimModel

    assert isinstance(model, SimModel)
    points = {(t.row_channel, t.column_channel) for t in model.touches}
    return (
        f"{len(model.bodies)} bodies, {len(model.joints)} hinges, {len(model.motors)} motors, "
        f"{len(model.tendons)} cables, {len(points)} sensing points "
        f"({len(model.touches)} touch sites), "
        f"{model.mass * 1000:.1f} g"
    )


def register(app: typer.Typer) -> None:
    app.add_typer(sim_app, name="sim")
