"""The Studio's files: Save writes only the cages that moved, Export checks its folder before
it builds anything, a file that is not a design is refused in one line, and the Make folder
starts as an absolute path beside the design."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import ROOT
from handloom.shape.edits import Edit
from handloom.studio.state import StudioState
from studio_helpers import egg_studio


@pytest.fixture
def egg(tmp_path):
    yield from egg_studio(tmp_path)


def test_save_writes_only_the_cages_that_moved(egg, tmp_path):
    state = egg.state
    shipped = json.loads((ROOT / "examples" / "egg.json").read_text())["shape"]["cage"]
    state.save(tmp_path / "again.json")
    assert set(json.loads((tmp_path / "again.json").read_text())["shape"]["cage"]) == set(shipped)
    tip = state.assembly.design.node("t12").id
    vertex = int(state.assembly.cage.index[tip][-1])
    to = state.shape.points[vertex] + np.array([1.0, 0.0, 0.0])
    state.edit_shape(Edit(op="move", vertex=vertex, to=tuple(float(c) for c in to)))
    state.save(tmp_path / "moved.json")
    cages = json.loads((tmp_path / "moved.json").read_text())["shape"]["cage"]
    owners = {state.assembly.placed[n].name for n, index in state.assembly.cage.index.items()
              if vertex in set(int(v) for v in index)}  # fmt: skip
    assert set(cages) == set(shipped) | owners, "the joints' round-off is not a move"
    reopened = StudioState.open(tmp_path / "moved.json")
    assert np.allclose(reopened.shape.points, state.shape.points, atol=1e-3)


def test_export_under_a_file_is_refused_before_anything_is_built(egg, tmp_path):
    (tmp_path / "plain.txt").write_text("a file")
    before = sorted(tmp_path.rglob("*"))
    for folder, said in ((tmp_path / "plain.txt" / "package", "plain.txt is a file, not a folder"),
                         (tmp_path / "plain.txt", "exists and is not a folder")):  # fmt: skip
        egg.make.folder.value = str(folder)
        assert not egg.do(egg.make.export, locked=False)
        assert said in egg.message.content and "NotADirectoryError" not in egg.message.content
        assert "checking" not in egg.make.report.content, "the panel is not left mid-build"
    assert sorted(tmp_path.rglob("*")) == before


def test_export_never_replaces_a_folder_of_other_files_or_the_designs(egg, tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    before = sorted(tmp_path.rglob("*"))
    for folder, said in ((mine, "is not a package (no report.json)"),
                         (tmp_path, "holds the design file")):  # fmt: skip
        egg.make.folder.value = str(folder)
        assert not egg.do(egg.make.export, locked=False)
        assert said in egg.message.content
    assert sorted(tmp_path.rglob("*")) == before
    assert (mine / "notes.txt").read_text() == "keep me"


def test_a_file_that_is_not_a_design_is_refused_in_one_line(egg, tmp_path):
    report = tmp_path / "report.json"
    report.write_text(json.dumps({"parts": [], "bom": [], "checks": {}, "knitting": [],
                                  "sim": {}, "title": "x"}))  # fmt: skip
    egg.path_text.value = str(report)
    assert not egg.do(egg._reopen)
    message = egg.message.content
    assert "not a handloom design" in message and message.count(";") <= 1, message
    assert "\n" not in message and "Field required" not in message
    assert egg.state.path == tmp_path / "egg.json", "the design open is still the egg"


def test_the_make_folder_starts_beside_the_design(egg, tmp_path):
    assert egg.make.folder.value == str(tmp_path / "egg-build")
