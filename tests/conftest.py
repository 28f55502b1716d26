"""Shared fixtures and helpers for the handloom tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from handloom.grammar.design import Step
from handloom.grammar.rules import Grammar, reference_grammar

ROOT = Path(__file__).resolve().parent.parent
REFERENCE_TOML = ROOT / "src" / "handloom" / "grammar" / "reference_grammar.toml"


@pytest.fixture(scope="session")
def grammar() -> Grammar:
    return reference_grammar()


def s(rule: str, at: str, **options: str | int) -> Step:
    """A step, briefly."""
    return Step(rule=rule, at=at, **options)  # type: ignore[arg-type]
