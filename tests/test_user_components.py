"""A user's own component from a mesh and a spec file: it builds, and bad specs are named."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import trimesh

from conftest import ROOT
from geometry_helpers import check_design
from handloom.design_file import load_design
from handloom.errors import HandloomError
from handloom.grammar.rules import load_grammar

EXAMPLE = ROOT / "examples" / "components"


def test_the_shipped_user_component_builds_into_a_printable_hand() -> None:
    design, _ = load_design(EXAMPLE / "pad_hand.json")
    assert design.complete and design.counts()["d"] == 2
    checked = check_design(design)
    assert checked.problems() == []
    tips = [p for p in checked.parts.parts if any(n.startswith("d") for n in p.nodes)]
    assert len(tips) == 2


def test_a_grammar_extends_the_reference_grammar() -> None:
    grammar = load_grammar(EXAMPLE / "grammar.toml")
    assert "Rf16" in grammar.rules and "Rf15" in grammar.rules
    assert grammar.component_of("d").model == "pad_tip.toml"


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    for name in ("grammar.toml", "pad_tip.toml", "pad_tip.stl", "pad_hand.json"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    return tmp_path


def _build(folder: Path) -> None:
    design, _ = load_design(folder / "pad_hand.json")
    check_design(design)


def test_a_mesh_outside_its_cage_is_named(workspace: Path) -> None:
    (workspace / "pad_tip.toml").write_text('mesh = "pad_tip.stl"\n[cage]\nlength = 12.0\n')
    with pytest.raises(
        HandloomError,
        match=r"pad_tip.toml: piece 'body': \d+ of \d+ mesh vertices lie outside the cage",
    ):
        _build(workspace)


def test_a_cage_face_that_does_not_mate_is_named(workspace: Path) -> None:
    corners = [[x, y, z] for z in (-12, 12) for y in (0, 24) for x in (-12, 12)]
    corners[0] = [-14, 0, -12]  # widen one corner of the proximal face
    rows = ", ".join(str(c) for c in corners)
    (workspace / "pad_tip.toml").write_text(f'mesh = "pad_tip.stl"\n[cage]\nvertices = [{rows}]\n')
    with pytest.raises(HandloomError, match=r"the proximal face .* must be the finger section"):
        _build(workspace)


def test_a_mesh_that_is_not_watertight_is_named(workspace: Path) -> None:
    mesh = trimesh.load_mesh(workspace / "pad_tip.stl")
    mesh.update_faces(mesh.faces[:, 0] != mesh.faces[0, 0])  # cut a hole
    mesh.export(workspace / "pad_tip.stl")
    with pytest.raises(HandloomError, match=r"pad_tip.stl is not watertight \(\d+ open edges\)"):
        _build(workspace)


def test_unknown_keys_and_missing_files_are_named(workspace: Path) -> None:
    (workspace / "pad_tip.toml").write_text(
        'mesh = "pad_tip.stl"\ncolour = "red"\n[cage]\nlength = 24.0\n'
    )
    with pytest.raises(HandloomError, match="colour: Extra inputs are not permitted"):
        _build(workspace)
    (workspace / "pad_tip.toml").write_text('mesh = "nowhere.stl"\n[cage]\nlength = 24.0\n')
    with pytest.raises(HandloomError, match=r"mesh file .*nowhere\.stl not found"):
        _build(workspace)


def test_a_joint_spec_must_match_the_grammar(workspace: Path) -> None:
    spec = 'mesh = "pad_tip.stl"\n[cage]\nlength = 24.0\n'
    joint = "[joint]\norigin = [0, 12, 0]\naxis = [1, 0, 0]\nrange = [0, 90]\n"
    (workspace / "pad_tip.toml").write_text(spec + joint)
    with pytest.raises(HandloomError, match="is no joint: remove \\[joint\\]"):
        _build(workspace)


def test_a_missing_spec_and_an_empty_mesh_are_named(workspace: Path) -> None:
    (workspace / "pad_tip.stl").write_bytes(b"")
    with pytest.raises(HandloomError, match=r"pad_tip\.stl"):
        _build(workspace)
    (workspace / "pad_tip.toml").unlink()
    with pytest.raises(
        HandloomError, match=r"pad_tip\.toml: the component spec of 'pad_tip' is missing"
    ):
        _build(workspace)


def test_a_mesh_that_does_not_reach_its_faces_is_named(workspace: Path) -> None:
    mesh = trimesh.load_mesh(workspace / "pad_tip.stl")
    mesh.apply_translation((0, 2.0, 0))
    mesh.export(workspace / "pad_tip.stl")
    (workspace / "pad_tip.toml").write_text('mesh = "pad_tip.stl"\n[cage]\nlength = 30.0\n')
    with pytest.raises(HandloomError, match="must reach the cage's proximal face"):
        _build(workspace)
