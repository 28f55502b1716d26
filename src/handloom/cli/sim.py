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


CacheOpt = Annotated[
    Path | None,
    typer.Option(help="Where convex pieces are kept between runs [~/.cache/handloom/collision]."),
]
NoCacheOpt = Annotated[bool, typer.Option("--no-cache", help="Compute every convex piece again.")]


def _model(path: Path, cache: Path | None, no_cache: bool) -> object:
    """The simulation model of the design file at ``path`` (raises HandloomError)."""
    from handloom.design_file import load_design
    from handloom.parts.assembly import assemble
    from handloom.shape.record import shape_from_record
    from handloom.sim.from_design import design_sim_model

    design, record = load_design(path)
    shape = shape_from_record(assemble(design), record.shape, str(path)) if record.shape else None
    return design_sim_model(
        design,
        shape,
        record.sensors,
        title=path.stem,
        cache=None if no_cache else (cache or default_cache()),
    )


def _video_line(video: object) -> str:
    from handloom.sim.video import Video

    assert isinstance(video, Video)
    width, height = video.size
    return (
        f"video: {video.frames} frames, {video.seconds:.1f} s at {video.fps} fps, "
        f"{width} × {height} → {video.path}"
    )


@sim_app.command("export")
def export_command(
    path: DesignArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="The folder to write into.")],
    cache: CacheOpt = None,
    no_cache: NoCacheOpt = False,
    picture: Annotated[
        Path | None, typer.Option("--png", help="Also draw the model at rest (offscreen).")
    ] = None,
    video: Annotated[
        Path | None,
        typer.Option("--video", help="Also film every motor closing and opening (.mp4)."),
    ] = None,
) -> None:
    """Write DIR/hand.xml (MuJoCo), DIR/hand.urdf and DIR/meshes/*.stl for a complete design;
    on any error nothing is written."""
    from handloom.files import check_replaceable_folder
    from handloom.sim.export import MJCF_NAME, write_sim
    from handloom.sim.model import SimModel

    out, _ = consoles()
    try:
        check_replaceable_folder(output, MJCF_NAME, "simulation export", path)
        if video is not None:
            from handloom.sim.video import check_target

            check_target(video, (640, 480))
        model = _model(path, cache, no_cache)
        assert isinstance(model, SimModel)
        written = write_sim(model, output)
        if picture is not None:
            from handloom.sim.render import render_png

            render_png(written, picture)
        filmed = None
        if video is not None:
            from handloom.sim.video import write_video

            filmed = write_video(written, video)
    except HandloomError as error:
        fail(str(error))
    except OSError as error:
        fail(f"{error.filename or output}: cannot write: {error.strerror}")
    out.print(summary(model) + f" → {written.parent}/")
    out.print("  hand.xml  hand.urdf  meshes/*.stl")
    if filmed is not None:
        out.print(_video_line(filmed))


@sim_app.command("video")
def video_command(
    path: Annotated[
        Path,
        typer.Argument(
            help="The design file (JSON), or a hand.xml written by `sim export` or `build`.",
            show_default=False,
        ),
    ],
    output: Annotated[Path, typer.Option("-o", "--output", help="The video to write (.mp4).")],
    one_by_one: Annotated[
        bool,
        typer.Option("--one-by-one", help="Close and open each motor alone, one after another."),
    ] = False,
    fps: Annotated[int, typer.Option(help="Frames per simulated second.", min=1)] = 30,
    width: Annotated[int, typer.Option(help="Width in pixels (a multiple of 16).")] = 640,
    height: Annotated[int, typer.Option(help="Height in pixels (a multiple of 16).")] = 480,
    cache: CacheOpt = None,
    no_cache: NoCacheOpt = False,
) -> None:
    """Film the hand in simulation, drawn offscreen: every motor closes its joint and opens it
    again (all together unless --one-by-one); real time, the camera framing the hand."""
    import tempfile

    from handloom.sim.export import write_sim
    from handloom.sim.model import SimModel
    from handloom.sim.video import check_target, write_video

    out, _ = consoles()
    try:
        check_target(output, (width, height))
        if path.suffix.lower() == ".xml":
            if not path.is_file():
                fail(f"{path}: no such model file")
            filmed = write_video(path, output, fps=fps, size=(width, height), one_by_one=one_by_one)
        else:
            model = _model(path, cache, no_cache)
            assert isinstance(model, SimModel)
            with tempfile.TemporaryDirectory(prefix="handloom-video-") as folder:
                xml = write_sim(model, Path(folder) / "sim")
                filmed = write_video(
                    xml, output, fps=fps, size=(width, height), one_by_one=one_by_one
                )
    except HandloomError as error:
        fail(str(error))
    except OSError as error:
        fail(f"{error.filename or output}: cannot write: {error.strerror}")
    out.print(_video_line(filmed))


def summary(model: object) -> str:
    from handloom.sim.model import SimModel
    from handloom.sim.model import summary as model_summary

    assert isinstance(model, SimModel)
    return model_summary(model)


def register(app: typer.Typer) -> None:
    app.add_typer(sim_app, name="sim")
