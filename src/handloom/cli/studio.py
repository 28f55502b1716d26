"""The ``studio`` command: the design interface in the browser."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.text import Text

from handloom.cli.app import consoles
from handloom.errors import HandloomError


def register(app: typer.Typer) -> None:
    @app.command("studio")
    def studio_command(
        path: Annotated[
            Path | None,
            typer.Argument(help="The design file to edit (a new one if it does not exist)."),
        ] = None,
        port: Annotated[int, typer.Option(help="The port (the next free one if taken).")] = 8080,
        host: Annotated[str, typer.Option(help="The address to serve on.")] = "127.0.0.1",
    ) -> None:
        """Open the Studio: apply rules, reshape and export in the browser."""
        from handloom.studio.server import Studio
        from handloom.studio.state import StudioState

        out, err = consoles()
        try:
            if path is not None and path.exists():
                state = StudioState.open(path)
            else:
                state = StudioState.new()
                state.path = path
        except HandloomError as error:
            err.print(Text.assemble(("error:", "bold red"), " ", str(error)))
            raise typer.Exit(1) from error
        studio = Studio(state, host=host, port=port)
        out.print(f"handloom Studio on {studio.url} (Ctrl-C stops it)")
        try:
            studio.server.sleep_forever()
        except KeyboardInterrupt:
            studio.stop()
