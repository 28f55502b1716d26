"""Design files: JSON-path validation, replay errors, byte-exact round trips, atomic writes."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from conftest import ROOT
from handloom.design_file import load_design, save_design
from handloom.errors import DesignFileError
from handloom.paper.hands import PAPER_HANDS

EXAMPLES = ROOT / "examples"


@pytest.mark.parametrize("name", list(PAPER_HANDS))
def test_shipped_examples_are_the_recipes_and_round_trip_byte_for_byte(name, tmp_path):
    from handloom.paper.sensors import paper_sensors_record
    from handloom.paper.shapes import paper_shape_record

    shipped = EXAMPLES / f"{name}.json"
    design, record = load_design(shipped)
    assert design.key() == PAPER_HANDS[name].design().key()
    assert design.locked == PAPER_HANDS[name].design().locked
    assert record.shape == paper_shape_record(name, design), "the paper's shape"
    assert record.sensors == paper_sensors_record(name, design, record.shape), "its sensors"
    copy = tmp_path / shipped.name
    save_design(copy, design, shape=record.shape, sensors=record.sensors)
    assert copy.read_bytes() == shipped.read_bytes()


def _write(tmp_path: Path, document: object) -> Path:
    path = tmp_path / "d.json"
    path.write_text(json.dumps(document) if not isinstance(document, str) else document)
    return path


def _egg_document() -> dict:
    return json.loads((EXAMPLES / "egg.json").read_text())


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (
            lambda d: d["derivation"][2].update(side="north"),
            r"\$\.derivation\[2\]\.side: Input should be 'up'",
        ),
        (
            lambda d: d["derivation"][0].update(colour="red"),
            r"\$\.derivation\[0\]\.colour: Extra inputs",
        ),
        (lambda d: d.pop("schema_version"), r"\$\.schema_version: Field required"),
        (lambda d: d.update(schema_version=7), r"\$\.schema_version: this handloom reads schema 1"),
        (lambda d: d.update(schema_version=True), r"\$\.schema_version: .* the file has True"),
        (
            lambda d: d["derivation"][9].update(branches=True),
            r"\$\.derivation\[9\]\.branches: Input should be a valid integer",
        ),
        (
            lambda d: d.update(grammar="a\u0000b"),
            r"\$\.grammar: .*cannot read the grammar file: embedded null",
        ),
        (
            lambda d: d["derivation"][3].update(rule="Rp4", side="up"),
            r"\$\.derivation\[3\]: Rp4 at C2 side up: C2's up side carries k3",
        ),
        (
            lambda d: d["derivation"].insert(0, {"rule": "Rf2", "at": "P"}),
            r"\$\.derivation\[0\]: Rf2 at P: finger rules wait for the palm: it has no knuckle yet",
        ),
        (
            lambda d: d["actuation"].update(locked=["c1"]),
            r"\$\.actuation\.locked\[0\]: c1 is not a joint",
        ),
        (
            lambda d: d["actuation"].update(locked=["k99"]),
            r"\$\.actuation\.locked\[0\]: there is no node k99",
        ),
        (lambda d: d.update(grammar="missing.toml"), r"\$\.grammar: .*missing\.toml: cannot read"),
        (
            lambda d: d.update(shape={"cages": []}),
            r"\$\.shape\.cages: Extra inputs are not permitted",
        ),
        (lambda d: d.update(shape={"cage": {"j7": [[0, 0]]}}), r"\$\.shape\.cage\.j7\[0\]"),
    ],
)
def test_a_bad_design_file_names_the_json_path_and_the_problem(tmp_path, edit, expected):
    import re

    document = _egg_document()
    edit(document)
    path = _write(tmp_path, document)
    with pytest.raises(DesignFileError) as caught:
        load_design(path)
    assert str(caught.value).startswith(str(path))
    assert re.search(expected, str(caught.value)), str(caught.value)


def test_not_json_is_reported_with_line_and_column(tmp_path):
    path = _write(tmp_path, '{\n  "schema_version": 1,\n  "derivation": [,]\n}\n')
    with pytest.raises(DesignFileError, match=r"not JSON: Expecting value at line 3 column 18"):
        load_design(path)


def test_a_file_that_is_not_utf8_is_reported(tmp_path):
    path = tmp_path / "bad.json"
    path.write_bytes(b"\xff{}")
    with pytest.raises(DesignFileError, match=r"bad\.json: not UTF-8 text \(byte 0\)"):
        load_design(path)


def test_a_missing_file_is_reported(tmp_path):
    with pytest.raises(DesignFileError, match="cannot read the design file: No such file"):
        load_design(tmp_path / "none.json")


def test_a_failed_write_leaves_the_old_file_whole(tmp_path, monkeypatch):
    path = tmp_path / "egg.json"
    path.write_bytes((EXAMPLES / "egg.json").read_bytes())
    before = path.read_bytes()
    design, _ = load_design(EXAMPLES / "scissors.json")

    def broken_replace(src: str, dst: str) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        save_design(path, design)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["egg.json"]  # no temporary file left behind


def test_a_design_with_a_user_grammar_finds_it_beside_the_file(tmp_path):
    grammar_text = (ROOT / "src" / "handloom" / "grammar" / "reference_grammar.toml").read_text()
    (tmp_path / "mine.toml").write_text(grammar_text.replace('name = "reference"', 'name = "mine"'))
    document = _egg_document()
    document["grammar"] = "mine.toml"
    design, record = load_design(_write(tmp_path, document))
    assert design.grammar.name == "mine" and record.grammar == "mine.toml"
    save_design(tmp_path / "again.json", design, record.grammar)
    assert json.loads((tmp_path / "again.json").read_text())["grammar"] == "mine.toml"
