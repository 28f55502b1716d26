"""The Studio's server without a browser: its panel handlers drive the state, the scene follows
(only the components an edit touched are redrawn), and refusals are shown, not raised."""

from __future__ import annotations

import shutil
from contextlib import contextmanager

import pytest

from conftest import ROOT
from handloom.design_file import load_design
from handloom.grammar.design import Step
from handloom.studio.server import Studio
from handloom.studio.state import StudioState


@contextmanager
def _paper_studio(tmp_path, name: str, port: int):
    """The Studio on a copy of a shipped example, driven through its view without a browser."""
    path = tmp_path / f"{name}.json"
    shutil.copy(ROOT / "examples" / f"{name}.json", path)
    made = Studio(StudioState.open(path), port=port)
    try:
        yield made.headless_view()
    finally:
        made.stop()


@pytest.fixture
def studio(tmp_path):
    path = tmp_path / "hand.json"
    state = StudioState.new()
    state.path = path
    made = Studio(state, port=18400)
    yield made.headless_view()
    made.stop()


def test_clicking_a_part_lists_its_rules_and_applying_redraws_it(studio):
    assert set(studio.parts) == {"W0 body"}
    studio.select("W0")
    grammar = studio.grammar
    assert any("Rp1" in option for option in grammar.rule_choice.options)
    grammar.rule_choice.value = next(o for o in grammar.rule_choice.options if "Rp1" in o)
    kept = studio.parts["W0 body"][0]
    studio.do(grammar.apply)
    assert "applied Rp1" in studio.message.content
    assert {"W0 body", "C1 body"} <= set(studio.parts)
    assert studio.shape.lines is not None, "the selected part shows its cage"
    assert studio.parts["W0 body"][0] is kept, "the wrist's mesh is the same: not sent again"
    studio.do(studio.state.undo)
    assert set(studio.parts) == {"W0 body"}


def test_a_rule_is_previewed_see_through_before_it_is_applied(studio):
    studio.select("W0")
    grammar = studio.grammar
    grammar.rule_choice.value = next(o for o in grammar.rule_choice.options if "Rp1" in o)
    assert "adds C1" in grammar.preview_text.content
    assert grammar.preview_handles, "the parts it would add are drawn"
    assert all(h.opacity is not None and h.opacity < 1 for h in grammar.preview_handles)
    assert not studio.state.undo_stack, "a preview changes nothing"
    assert set(studio.parts) == {"W0 body"}
    before = studio.state.current
    studio.do(grammar.apply)
    assert studio.state.undo_stack[-1][0] is before


def test_refusals_are_shown_and_change_nothing(studio):
    studio.do(studio.grammar.apply)  # nothing selected
    assert "Refused" in studio.message.content
    studio.shape.slide("lengthen", 1.2)
    assert "select a part first" in studio.message.content
    assert studio.shape.sliders["lengthen"].value == 1.0, "the slider goes back"
    assert not studio.state.undo_stack


def test_save_and_export_write_files(studio, tmp_path):
    state = studio.state
    state.apply(Step(rule="Rp1", at="W0", side="up"))
    studio.path_text.value = str(tmp_path / "saved.json")
    studio.do(studio._save)
    design, _ = load_design(tmp_path / "saved.json")
    assert design.key() == state.current.design.key()


def test_a_paper_hand_opens_and_exports_with_its_covers(tmp_path):
    with _paper_studio(tmp_path, "scissors", 18420) as studio:
        assert len(studio.parts) > 20
        studio.make.folder.value = str(tmp_path / "out")
        studio.do(studio.make.export, locked=False)
        assert (tmp_path / "out" / "sensor_map.json").exists()
        assert (tmp_path / "out" / "knit" / "thumb-rows.dat").exists()
        assert "exported" in studio.message.content


def test_touch_mode_shows_a_cover_and_clicking_toggles_a_stitch(tmp_path):
    from handloom.studio.server import SCALE

    with _paper_studio(tmp_path, "egg", 18440) as studio:
        touch = studio.touch
        touch.cover_choice.value = "finger1"
        knit, _ = touch.shown
        assert "6 sensing points" in touch.report.content
        assert touch.pattern.content.count("<svg") == 1, "the flat pattern is in the panel"
        before = touch.pattern.content
        target = next(s for s in knit.mesh.stitches if s.side == "palmar" and s.course == 30)
        origin = (target.position + 15 * target.normal) * SCALE
        studio.do(lambda: touch.toggle_at(origin, -target.normal))
        cover = studio.state.current.sensors.covers[0]
        assert (target.course, target.needle) in cover.sensing
        assert "sensing points" in touch.report.content
        assert touch.pattern.content != before, "the flat pattern shows the new point"
        studio.do(lambda: touch.toggle_at(origin, target.normal))  # pointing away
        assert "missed the cover" in studio.message.content
        # a new cover from the panel, on the selected part
        studio.select("j10")
        touch.cover_name.value = "back"
        for side, box in touch.side_boxes.items():
            box.value = side == "dorsal"
        studio.do(touch.add_cover)
        assert [c.name for c in studio.state.current.sensors.covers][-1] == "back"
        assert touch.cover_choice.value == "back"
        studio.do(touch.remove_cover)
        assert "back" not in [c.name for c in studio.state.current.sensors.covers]


def test_dragging_a_cage_handle_reshapes_or_snaps_back(tmp_path):
    import numpy as np

    from handloom.studio.server import SCALE

    with _paper_studio(tmp_path, "egg", 18460) as studio:
        studio.select("t9")
        shape = studio.shape
        assert not shape.handles and shape.lines is not None, "handles only when asked for"
        shape.show_handles.value = True
        assert len(shape.handles) == 8
        extents = np.ptp(studio.state.shape.points[studio.state.assembly.cage.index[
            studio.state.assembly.design.node("t9").id]], axis=0) * SCALE  # fmt: skip
        assert all(shape.sizes[v] <= 0.6 * np.median(extents) for v in shape.handles), (
            "sized to the part"
        )
        vertex = sorted(shape.handles)[-1]
        start = studio.state.shape.points[vertex].copy()
        for step in (0.5, 1.0):  # one drag, two moves: one step to undo
            shape.drag(vertex, start + np.array([step, 0.0, 0.0]))
        moved = start + np.array([1.0, 0.0, 0.0])
        assert np.allclose(studio.state.shape.points[vertex], moved)
        assert "shape move" in studio.message.content
        assert len(studio.state.undo_stack) == 1
        assert "t9" in studio.state.current.shape.cage
        shape.drag(vertex, start + np.array([0.0, -60.0, 0.0]))  # through the part: refused
        assert "Refused" in studio.message.content and "let go" in studio.message.content
        assert np.allclose(studio.state.shape.points[vertex], moved)
        shape._dropped(vertex)  # let go: the handle goes back where the point is
        assert np.allclose(np.array(shape.handles[vertex].position) / SCALE, moved)
        studio.do(studio.state.undo)
        assert np.allclose(studio.state.shape.points[vertex], start)


def test_sliders_edit_live_and_a_gesture_is_one_undo(tmp_path):
    with _paper_studio(tmp_path, "egg", 18480) as studio:
        studio.select("t16")
        shape, state = studio.shape, studio.state
        length = _length(state, "t16")
        for value in (1.1, 1.2, 1.3):
            shape.sliders["lengthen"].value = value  # as the browser sets it
        assert abs(_length(state, "t16") / length - 1.3) < 0.02
        assert len(state.undo_stack) == 1, "one slider gesture, one step"
        lengthened = _length(state, "t16")
        shape.sliders["widen"].value = 1.1
        assert shape.sliders["lengthen"].value == 1.0, "a finished slider returns to neutral"
        assert abs(_length(state, "t16") - lengthened) < 0.5, "and keeps its edit"
        assert len(state.undo_stack) == 2
        shape.sliders["widen"].value = 2.0  # into its neighbour: refused, the slider goes back
        assert "would overlap" in studio.message.content
        assert shape.sliders["widen"].value == 1.1
        assert len(state.undo_stack) == 2
        shape.target.value = "its whole finger"
        shape.show_handles.value = True
        assert len(shape.handles) > 8, "the whole finger's cage"
        studio.do(state.undo)
        studio.do(state.undo)
        assert abs(_length(state, "t16") - length) < 1e-6


def _length(state, node: str) -> float:
    from handloom.shape.edits import component_frame

    assembly = state.assembly
    return component_frame(assembly, state.shape.points, assembly.design.node(node).id)[4]


def test_the_design_graph_beside_the_model_stays_in_step(studio):
    assert studio.grammar.graph.content.count("<svg") == 1
    before = studio.grammar.graph.content
    studio.state.apply(Step(rule="Rp1", at="W0", side="up"))
    assert studio.grammar.graph.content != before and "C1" in studio.grammar.graph.content
    studio.state.undo()
    assert studio.grammar.graph.content == before


def test_rules_are_listed_in_words_with_their_options_under_them(studio):
    from handloom.studio.grammar_panel import PREVIEW_COLOUR

    studio.select("W0")
    grammar = studio.grammar
    rules = list(grammar.rule_choice.options)
    assert "Rp1 at W0: add a palm connector beside the wrist" in rules
    assert len(rules) == len(set(rules)), "one entry per rule, not per option"
    grammar.rule_choice.value = "Rp1 at W0: add a palm connector beside the wrist"
    options = list(grammar.option_choice.options)
    assert any(o.startswith("side up (C on cell (0, 1))") for o in options), options
    assert "adds C1, a palm connector" in grammar.preview_text.content
    assert "blue" in grammar.preview_text.content
    preview = studio.cache.meshes(studio.state.preview(grammar.chosen()).assembly,
                                  studio.state.preview(grammar.chosen()).shape.points,
                                  frozenset({"C1"}), forget=False)  # fmt: skip
    assert preview and all(mesh.colour != PREVIEW_COLOUR for mesh in preview), (
        "the open parts keep their green: the preview's blue is its own"
    )


def test_at_a_knuckle_growing_a_finger_comes_before_capping_it():
    from handloom.design_file import load_design
    from handloom.grammar.derivation import derive
    from handloom.studio.state import Snapshot

    wing, _ = load_design(ROOT / "examples" / "wing_screw.json")
    for count in range(1, len(wing.steps)):
        state = StudioState(Snapshot(derive(wing.grammar, wing.steps[:count])))
        knuckles = [n.name for n in state.current.design.nodes.values()
                    if {"Rf1", "Rf3"} <= {a.step.rule for a in state.rules_at(n.name)}]  # fmt: skip
        if knuckles:
            break
    made = Studio(state, port=18490)
    try:
        view = made.headless_view()
        view.select(knuckles[0])
        rules = list(view.grammar.rule_choice.options)
        assert rules[0].startswith("Rf3") and "start a finger" in rules[0], rules
        cap = next(r for r in rules if r.startswith("Rf1"))
        assert rules.index(cap) > rules.index(rules[0]) and "cap this knuckle" in cap
        assert "Preview: adds" in view.grammar.preview_text.content, "the finger previewed"
    finally:
        made.stop()


def test_the_graph_shows_the_selection_at_a_readable_size_and_the_part_list_sets_it(studio):
    studio.state.apply(Step(rule="Rp1", at="W0", side="up"))
    graph = studio.grammar.graph.content
    assert 'width="100%"' not in graph and "overflow:auto" in graph, "its own size, scrolling"
    studio.grammar.part_choice.value = "C1"  # chosen by name
    assert studio.selected == "C1"
    assert 'data-node="C1"] circle' in studio.grammar.graph.content, "ringed in the graph"
    studio.select("W0")
    assert studio.grammar.part_choice.value == "W0"


def test_a_part_clicked_in_the_graph_is_selected_and_a_stale_name_refused(studio):
    studio.state.apply(Step(rule="Rp1", at="W0", side="up"))
    graph = studio.grammar.graph.content
    assert "onclick=" in graph and 'class="handloom-graph"' in graph, "clicks in the graph"
    studio.grammar.graph_pick.value = "C1"  # as the page's click handler writes it
    assert studio.selected == "C1" and studio.grammar.graph_pick.value == "", "ready again"
    assert 'data-node="C1"] circle' in studio.grammar.graph.content
    studio.grammar.graph_pick.value = "Q99"  # a part gone since the graph was drawn
    assert "Refused" in studio.message.content and "Q99" in studio.message.content
    assert studio.selected == "C1"
