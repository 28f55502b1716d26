"""The Studio's server without a browser: its panel handlers drive the state, the scene follows
(only the components an edit touched are redrawn), and refusals are shown, not raised."""

from __future__ import annotations

import shutil
from contextlib import contextmanager

import pytest

from conftest import ROOT
from handloom.design import Step
from handloom.design_file import load_design
from handloom.studio_server import Studio
from handloom.studio_state import StudioState


@contextmanager
def _paper_studio(tmp_path, name: str, port: int):
    """The Studio on a copy of a shipped example."""
    path = tmp_path / f"{name}.json"
    shutil.copy(ROOT / "examples" / f"{name}.json", path)
    made = Studio(StudioState.open(path), port=port)
    try:
        yield made
    finally:
        made.stop()


@pytest.fixture
def studio(tmp_path):
    path = tmp_path / "hand.json"
    state = StudioState.new()
    state.path = path
    made = Studio(state, port=18400)
    yield made
    made.stop()


def test_clicking_a_part_lists_its_rules_and_applying_redraws_it(studio):
    assert set(studio.handles) == {"W0 body"}
    studio.select("W0")
    assert any("Rp1" in option for option in studio.rule_choice.options)
    studio.rule_choice.value = next(o for o in studio.rule_choice.options if "Rp1" in o)
    kept = studio.handles["W0 body"]
    studio._do(studio._apply)
    assert "applied Rp1" in studio.message.content
    assert {"W0 body", "C1 body"} <= set(studio.handles)
    assert "cage lines" in studio.handles, "the selected part shows its cage"
    assert studio.handles["W0 body"] is not kept, "the parent is redrawn with its new port"
    studio._do(studio.state.undo)
    assert {h for h in studio.handles if not h.startswith("cage")} == {"W0 body"}


def test_refusals_are_shown_and_change_nothing(studio):
    studio._do(studio._apply)  # nothing selected
    assert "Refused" in studio.message.content
    studio._do(studio._edit)
    assert "select a part first" in studio.message.content
    assert not studio.state.undo_stack


def test_save_and_export_write_files(studio, tmp_path):
    state = studio.state
    state.apply(Step(rule="Rp1", at="W0", side="up"))
    studio.path_text.value = str(tmp_path / "saved.json")
    studio._do(studio._save)
    design, _ = load_design(tmp_path / "saved.json")
    assert design.key() == state.current.design.key()


def test_a_paper_hand_opens_and_exports_with_its_covers(tmp_path):
    with _paper_studio(tmp_path, "scissors", 18420) as studio:
        assert len(studio.handles) > 20
        studio.export_text.value = str(tmp_path / "out")
        studio._do(studio._export)
        assert (tmp_path / "out" / "sensor_map.json").exists()
        assert (tmp_path / "out" / "knit" / "thumb-rows.dat").exists()
        assert "exported" in studio.message.content


def test_touch_mode_shows_a_cover_and_clicking_toggles_a_stitch(tmp_path):
    from handloom.studio_server import SCALE

    with _paper_studio(tmp_path, "egg", 18440) as studio:
        studio.cover_choice.value = "finger1"
        studio._show_cover()
        knit, _ = studio.shown_cover
        assert "6 sensing points" in studio.cover_report.content
        target = next(s for s in knit.mesh.stitches if s.side == "palmar" and s.course == 30)
        origin = (target.position + 15 * target.normal) * SCALE
        studio._do(lambda: studio.toggle_at(origin, -target.normal))
        cover = studio.state.current.sensors.covers[0]
        assert (target.course, target.needle) in cover.sensing
        assert "sensing points" in studio.cover_report.content
        studio._do(lambda: studio.toggle_at(origin, target.normal))  # pointing away
        assert "missed the cover" in studio.message.content
        # a new cover from the panel, on the selected part
        studio.select("j10")
        studio.cover_name.value = "back"
        for side, box in studio.side_boxes.items():
            box.value = side == "dorsal"
        studio._do(studio._add_cover)
        assert [c.name for c in studio.state.current.sensors.covers][-1] == "back"
        assert studio.cover_choice.value == "back"


def test_dragging_a_cage_handle_reshapes_or_snaps_back(tmp_path):
    import numpy as np

    from handloom.studio_server import SCALE

    with _paper_studio(tmp_path, "egg", 18460) as studio:
        studio.select("t9")
        vertices = [name for name in studio.handles if name.startswith("cage v")]
        assert len(vertices) == 8 and "cage lines" in studio.handles
        vertex = int(vertices[-1][6:])
        start = studio.state.shape.points[vertex].copy()
        moved = start + np.array([1.0, 0.0, 0.0])
        studio.drag(vertex, moved)
        assert np.allclose(studio.state.shape.points[vertex], moved)
        assert "shape move" in studio.message.content
        cage = studio.state.current.shape.cage
        assert "t9" in cage
        studio.drag(vertex, start + np.array([0.0, -60.0, 0.0]))  # through the part: refused
        assert "Refused" in studio.message.content
        assert np.allclose(studio.state.shape.points[vertex], moved)
        handle = studio.handles[f"cage v{vertex}"]
        assert np.allclose(np.array(handle.position) / SCALE, moved)


def test_the_design_graph_beside_the_model_stays_in_step(studio):
    assert studio.graph.content.count("<svg") == 1
    before = studio.graph.content
    studio.state.apply(Step(rule="Rp1", at="W0", side="up"))
    assert studio.graph.content != before and "C1" in studio.graph.content
    studio.state.undo()
    assert studio.graph.content == before
