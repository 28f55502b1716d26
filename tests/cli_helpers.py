"""The handloom CLI run in-process, as the tests run it."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from handloom.cli import app

runner = CliRunner()


def run(*args: str | Path, code: int = 0) -> str:
    """The output of ``handloom ARGS``, failing the test unless it exits with ``code``."""
    result = runner.invoke(app, [str(a) for a in args], catch_exceptions=False)
    assert result.exit_code == code, result.output
    return result.output
