"""Shared fixtures and helpers for the handloom tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from handloom.grammar.design import Step
from handloom.grammar.rules import Grammar, reference_grammar

ROOT = Path(__file__).resolve().parent.parent
REFERENCE_TOML = ROOT / "src" / "handloom" / "grammar" / "reference_grammar.toml"


@pytest.fixture(scope="session")
def _test_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("xdg-cache")


@pytest.fixture(autouse=True)
def _cache_outside_home(_test_cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A build's simulation keeps convex pieces in $XDG_CACHE_HOME: not the user's, in tests."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(_test_cache))


@pytest.fixture(scope="session")
def grammar() -> Grammar:
    return reference_grammar()


def s(rule: str, at: str, **options: str | int) -> Step:
    """A step, briefly."""
    return Step(rule=rule, at=at, **options)  # type: ignore[arg-type]
