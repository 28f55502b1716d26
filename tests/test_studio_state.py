"""The Studio's document without a browser: every kind of edit, refusals that change nothing,
one history for undo and redo, saving, and every open view told what changed."""

from __future__ import annotations

import shutil

import pytest

from conftest import ROOT
from handloom.design_file import CoverRecord, load_design
from handloom.grammar.derivation import derive
from handloom.grammar.design import Step
from handloom.shape.edits import Edit
from handloom.studio.state import Snapshot, StudioError, StudioState, Update

EXAMPLES = ROOT / "examples"


@pytest.fixture
def egg(tmp_path) -> StudioState:
    path = tmp_path / "egg.json"
    shutil.copy(EXAMPLES / "egg.json", path)
    return StudioState.open(path)


def test_a_palm_cell_lists_the_rules_that_close_the_palm():
    design, _ = load_design(ROOT / "examples" / "wing_screw.json")
    open_palm = derive(design.grammar, design.steps[:-1])
    state = StudioState(Snapshot(open_palm))
    cell = next(n.name for n in open_palm.nodes.values() if n.cell is not None)
    assert "Rf2 at P" in [a.step.describe() for a in state.rules_at(cell)]
    state.apply(next(a.step for a in state.rules_at(cell) if a.step.at == "P"))
    assert state.current.design.complete


def test_rules_apply_and_undo_redo_in_a_new_design():
    state = StudioState.new()
    rules = {a.step.rule for a in state.rules_at("W0")}
    assert "Rp1" in rules
    update = state.apply(Step(rule="Rp1", at="W0", side="up"))
    assert "C1" in update.nodes and state.dirty
    key = state.current.design.key()
    state.undo()
    assert len(state.current.design.steps) == 0
    state.redo()
    assert state.current.design.key() == key
    with pytest.raises(StudioError, match="nothing to redo"):
        state.redo()


def test_a_refused_edit_changes_nothing(egg):
    before = egg.current
    with pytest.raises(StudioError):
        egg.apply(Step(rule="Rp1", at="W0", side="up"))  # the palm is closed
    with pytest.raises(StudioError, match=r"between 0\.2 and 5"):
        egg.edit_shape(Edit(op="widen", part="j7", by=0.05))
    with pytest.raises(StudioError, match=r"fold|flatten|thin|knife|collide|printer"):
        egg.edit_shape(Edit(op="widen", part="j7", by=0.25))
    with pytest.raises(StudioError, match="no stitch"):
        egg.toggle_stitch("finger1", 500, 3)
    assert egg.current is before and not egg.undo_stack and not egg.dirty


def test_one_history_over_shape_sensors_and_rules(egg):
    start = egg.current
    egg.edit_shape(Edit(op="lengthen", part="a8", by=1.1))
    assert egg.current.shape != start.shape
    egg.toggle_stitch("finger1", 30, 26)
    assert (30, 26) in egg.current.sensors.covers[0].sensing
    egg.toggle_stitch("finger1", 30, 26)
    assert (30, 26) not in egg.current.sensors.covers[0].sensing
    egg.add_cover(CoverRecord(name="back", start="j10", sides=("dorsal",)))
    assert [u for _, u in egg.undo_stack] == [
        "shape lengthen", "toggle finger1 30,26", "toggle finger1 30,26", "cover back",
    ]  # fmt: skip
    for _ in range(4):
        egg.undo()
    assert egg.current == start and not egg.dirty
    egg.redo()
    assert egg.current.shape != start.shape


def test_save_writes_the_file_and_save_as_moves_it(egg, tmp_path):
    egg.toggle_stitch("finger2", 30, 24)
    assert egg.dirty
    egg.save()
    assert not egg.dirty
    _, record = load_design(egg.path)
    assert (30, 24) in record.sensors.covers[1].sensing
    other = tmp_path / "copy.json"
    egg.save(other)
    assert egg.path == other and other.read_bytes() == (tmp_path / "egg.json").read_bytes()
    fresh = StudioState.new()
    with pytest.raises(StudioError, match="no file yet"):
        fresh.save()


def test_every_view_hears_each_update(egg):
    heard: list[list[Update]] = [[], []]
    for log in heard:
        egg.listeners.append(log.append)
    egg.edit_shape(Edit(op="widen", part="t9", by=1.1))
    egg.undo()
    assert [u.what for u in heard[0]] == ["shape widen", "undid shape widen"]
    assert heard[0] == heard[1]
    assert "t9" in heard[0][0].nodes and heard[0][1].all


def test_covers_kept_between_toggles_are_the_covers_a_build_makes(egg):
    from handloom.knit.programs import knit_covers

    egg.toggle_stitch("finger1", 30, 26)
    egg.toggle_stitch("finger1", 31, 26)
    kept = knit_covers(egg.assembly, egg.shape, egg.current.sensors, cache=egg.knit_cache())
    fresh = knit_covers(egg.assembly, egg.shape, egg.current.sensors)
    assert [k.programs for k in kept] == [k.programs for k in fresh]
    assert [k.dat for k in kept] == [k.dat for k in fresh]
    egg.edit_shape(Edit(op="lengthen", part="t9", by=1.1))
    assert not egg.knit_cache().covers, "a new shape starts a new cache"
