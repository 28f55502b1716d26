"""The ``handloom`` command line: a thin shell over the library, one module per family of
commands.

Takes: command-line arguments and design files. Gives: design files, fabrication packages and
reports, through the library's own functions only. Open ``app`` first (the Typer app, its
consoles and errors), then the module of the command at hand: ``grammar`` (example, new, rules,
apply, undo, lock, show, graph, count, random), ``make`` (build, model), ``shape``, ``sensors``,
``sim`` (sim export), ``task`` (task run, task list) and ``studio``.
"""

from __future__ import annotations

from handloom.cli import grammar as _grammar_commands  # noqa: F401  (they register on import)
from handloom.cli.app import app
from handloom.cli.make import register as _register_make
from handloom.cli.sensors import register as _register_sensors
from handloom.cli.shape import register as _register_shape
from handloom.cli.sim import register as _register_sim
from handloom.cli.studio import register as _register_studio
from handloom.cli.task import register as _register_task

# In this order, as ``handloom --help`` lists them.
_register_make(app)
_register_shape(app)
_register_sensors(app)
_register_sim(app)
_register_task(app)
_register_studio(app)


def main() -> None:
    app()


__all__ = ["app", "main"]
