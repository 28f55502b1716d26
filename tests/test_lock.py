"""The lock (requirements/lock.txt) is what `make` installs: every dependency pinned exactly,
each pin inside pyproject.toml's range, and the environment running the suite is the locked one."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import Marker
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements" / "lock.txt"
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)\s*(?:;\s*([^\\]+?))?\s*\\?$")


def locked_pins(text: str) -> dict[str, str]:
    """The lock's pins that apply on this machine (a universal lock has per-platform lines)."""
    pins: dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if not line or line[0] in " #":
            continue
        match = PIN.match(line)
        if match is None:
            raise AssertionError(f"{LOCK.name}:{number}: not an exact pin: {line!r}")
        name, version, marker = match.groups()
        if marker is None or Marker(marker).evaluate():
            pins[canonicalize_name(name)] = version
    return pins


def project_requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    listed = project["dependencies"] + project["optional-dependencies"]["dev"]
    return [Requirement(text) for text in listed]


def test_every_line_of_the_lock_is_an_exact_pin_with_hashes() -> None:
    text = LOCK.read_text()
    pins = locked_pins(text)
    assert len(pins) > 50
    blocks = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 2)[2])
    for block in blocks:
        assert "--hash=sha256:" in block, f"{LOCK.name}: a pin without a hash: {block[:60]!r}"


def test_every_direct_dependency_is_locked_inside_its_range() -> None:
    pins = locked_pins(LOCK.read_text())
    for requirement in project_requirements():
        name = canonicalize_name(requirement.name)
        assert name in pins, f"{requirement} is in pyproject.toml, not in {LOCK.name}: make lock"
        assert requirement.specifier.contains(pins[name], prereleases=True), (
            f"{LOCK.name} pins {name}=={pins[name]}, outside pyproject.toml's {requirement}: "
            "run make lock"
        )


def test_the_running_environment_is_the_locked_one() -> None:
    pins = locked_pins(LOCK.read_text())
    installed = {canonicalize_name(d.metadata["Name"]): d.version for d in metadata.distributions()}
    wrong = {
        name: (installed.get(name), version)
        for name, version in pins.items()
        if installed.get(name) != version
    }
    assert not wrong, f"installed differs from {LOCK.name} (installed, locked): {wrong}"


def test_a_range_pin_in_the_lock_is_caught() -> None:
    with pytest.raises(AssertionError, match="not an exact pin"):
        locked_pins("numpy>=2.4 \\\n    --hash=sha256:00\n")
