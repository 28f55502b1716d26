"""The shape command says exactly what it did and takes only what an edit takes; a design file is
checked whole whatever the command reads it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cli_helpers import run
from conftest import ROOT


@pytest.fixture
def egg(tmp_path: Path) -> Path:
    path = tmp_path / "egg.json"
    run("example", "egg", "-o", path, "--rest")
    return path


def test_an_edit_reports_what_it_moved_not_what_was_moved_before(egg: Path) -> None:
    run("shape", egg, "lengthen", "--finger", "1", "--by", "1.3")
    output = run("shape", egg, "lengthen", "--finger", "2", "--by", "1.1")
    assert "lengthen: reshaped 7 component(s)" in output
    assert "f6" not in output.split("(")[0]  # finger 1's parts were moved by the first edit


def test_reset_of_one_finger_keeps_the_others(egg: Path) -> None:
    run("shape", egg, "lengthen", "--finger", "1", "--by", "1.3")
    run("shape", egg, "widen", "--finger", "2", "--by", "1.1")
    run("shape", egg, "reset", "--finger", "1")
    record = json.loads(egg.read_text())["shape"]
    assert record["edits"] == [{"op": "widen", "finger": 2, "by": 1.1}]
    assert "t9" not in record["cage"]
    assert record["cage"]  # finger 2 is still widened
    assert "reshaped: 0" not in run("shape", egg, "show")


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (("widen", "--finger", "1", "--by", "1.1", "--direction", "through"), "--direction"),
        (("lengthen", "--finger", "1", "--by", "1.1", "--vertex", "3"), "--vertex"),
        (("move", "--vertex", "3", "--to", "0,0,0", "--by", "2"), "--by"),
        (("reset", "--by", "2"), "reset takes only"),
    ],
)
def test_an_option_the_edit_does_not_take_is_refused(egg: Path, args: tuple[str, ...], says: str):
    before = egg.read_bytes()
    output = run("shape", egg, *args, code=1)
    assert says in output and len(output.strip().splitlines()) <= 2
    assert egg.read_bytes() == before


def test_a_number_that_is_not_one_is_a_one_line_error(egg: Path) -> None:
    output = run("shape", egg, "widen", "--finger", "1", "--by", "abc", code=1)
    assert output.strip() == (
        "error: --by abc: give a number, e.g. --by 1.2 (a factor) or --by 5 (mm)"
    )


def test_show_names_the_direction_and_leaves_out_settling_nudges(egg: Path) -> None:
    run("shape", egg, "shear", "--finger", "2", "--by", "4", "--direction", "through")
    output = run("shape", egg, "show")
    assert "shear finger 2 by 4 through" in output
    reshaped = output.splitlines()[0]
    assert "nudged under 0.05 mm" in reshaped or "reshaped: 7" in reshaped


def _broken(tmp_path: Path, change) -> Path:  # type: ignore[no-untyped-def]
    record = json.loads((ROOT / "examples" / "egg.json").read_text())
    change(record)
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(record))
    return path


@pytest.mark.parametrize(
    ("change", "says"),
    [
        (lambda r: r["shape"]["cage"].update(a8=r["shape"]["cage"]["a8"][:5]), "5 vertices"),
        (lambda r: r["shape"]["cage"]["a8"][0].__setitem__(0, 1e9), "less than or equal"),
        (lambda r: r["sensors"]["covers"][0]["sensing"].append([999, 3]), "no stitch at"),
    ],
)
@pytest.mark.parametrize("command", ["show", "rules"])
def test_show_and_rules_refuse_a_file_that_cannot_be_built(tmp_path, change, says, command):  # type: ignore[no-untyped-def]
    path = _broken(tmp_path, change)
    output = run(command, path, code=1)
    assert output.startswith("error:") and says in output
