"""The ``handloom`` Typer app and what every command shares: its consoles, its one-line errors
and the common argument types."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, NoReturn

import typer
from rich.console import Console
from rich.text import Text

app = typer.Typer(
    name="handloom",
    help="Design cable-driven, tactile-sensing robot hands: grammar rules to manufacturing files.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

DesignArg = Annotated[Path, typer.Argument(help="The design file (JSON).", show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON instead of text.")]


# Made per call so that the terminal width (COLUMNS) of this run is the one used. markup=False:
# paths and messages (``$.derivation[3]``, ``[options]``) are printed as they are.
def counted(count: int, word: str, plural: str | None = None) -> str:
    """The number and its word in agreement: "1 decrease", "3 decreases"."""
    return f"{count} {word if count == 1 else plural or word + 's'}"


def out() -> Console:
    return Console(highlight=False, soft_wrap=True, markup=False)


def err() -> Console:
    return Console(stderr=True, highlight=False, soft_wrap=True, markup=False)


def fail(message: str, code: int = 1) -> NoReturn:
    """Print ``error: message`` on standard error and end the command with ``code``."""
    err().print(Text.assemble(("error:", "bold red"), " ", message))
    raise typer.Exit(code)


def consoles() -> tuple[Console, Console]:
    """Standard output's console and standard error's, for a command that prints on both."""
    return out(), err()
