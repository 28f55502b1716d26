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
        host: Annotated[
            str,
            typer.Option(
                help="The address to serve on. Beyond loopback the page needs the secret link "
                "printed at start, and files stay under --root."
            ),
        ] = "127.0.0.1",
        root: Annotated[
            Path | None,
            typer.Option(
                help="Open, Save and Export only under this folder (beyond loopback: the "
                "design's folder unless given)."
            ),
        ] = None,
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
        if root is not None and not root.is_dir():
            err.print(Text.assemble(("error:", "bold red"), " ", f"{root}: not a folder"))
            raise typer.Exit(1)
        try:
            studio = Studio(state, host=host, port=port, root=root)
        except OSError as error:
            err.print(Text.assemble(("error:", "bold red"), " ", f"{host}:{port}: {error}"))
            raise typer.Exit(1) from error
        out.print(f"handloom Studio on {studio.url} (Ctrl-C stops it)")
        if studio.token is not None:
            err.print(Text.assemble(
                ("warning:", "bold yellow"),
                f" serving beyond this machine on {host}: anyone who has the link above can "
                f"open, save and export design files under {studio.root}. The link is the "
                "only key (plain HTTP: use it on a network you trust).",
            ))  # fmt: skip
        elif studio.root is not None:
            out.print(f"files are opened and saved only under {studio.root}")
        try:
            studio.server.sleep_forever()
        except KeyboardInterrupt:
            studio.stop()
