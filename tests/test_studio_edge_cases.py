"""The Studio where a designer's gestures are quick, files are bad, and rules rename parts:
events that arrive while an earlier one is being checked, relabelling rules, covers over what a
rule changes, unsaved work, and errors that are not refusals."""

from __future__ import annotations

import asyncio
import json
import shutil
import socket
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from conftest import ROOT
from handloom.design_file import load_design
from handloom.grammar.derivation import derive
from handloom.grammar.design import Step
from handloom.studio.scene import SCALE, SceneCache
from handloom.studio.server import Studio
from handloom.studio.state import Snapshot, StudioState
from handloom.studio.tab_view import TabView


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def _studio(state: StudioState):
    made = Studio(state, port=_port())
    try:
        yield made.headless_view()  # the panels, driven without a browser
    finally:
        made.stop()


def _egg(tmp_path: Path) -> StudioState:
    shutil.copy(ROOT / "examples" / "egg.json", tmp_path / "egg.json")
    return StudioState.open(tmp_path / "egg.json")


def _drawn_as_a_full_redraw_would(studio: TabView) -> bool:
    meshes = SceneCache().meshes(studio.state.assembly, studio.state.shape.points)
    return {m.node: m.version for m in meshes} == {k: v[1] for k, v in studio.parts.items()}


def test_a_relabelling_rule_leaves_no_old_part_drawn():
    state = StudioState.new()
    state.apply(Step(rule="Rp1", at="W0", side="up"))
    with _studio(state) as studio:
        studio.select("C1")
        grammar = studio.grammar
        grammar.rule_choice.value = next(o for o in grammar.rule_choice.options
                                         if o.startswith("Rp7"))  # fmt: skip
        assert "turns C1 into" in grammar.preview_text.content
        studio.do(grammar.apply)
        assert "C1 body" not in studio.parts
        assert _drawn_as_a_full_redraw_would(studio)


def test_a_handle_ends_where_the_browser_last_put_it(tmp_path):
    """Poses sent faster than they are checked: viser stores each in the handle, then calls
    back on its thread pool; the last pose wins, in the document and on screen."""
    from viser import _messages

    with _studio(_egg(tmp_path)) as studio:
        studio.select("t9")
        studio.shape.show_handles.value = True
        vertex = sorted(studio.shape.handles)[-1]
        start = studio.state.shape.points[vertex].copy()
        name = studio.shape.handles[vertex].name
        scene, loop = studio.server.scene, studio.server.get_event_loop()

        def browser(message: object, handler) -> None:
            asyncio.run_coroutine_threadsafe(handler(0, message), loop).result()

        browser(_messages.TransformControlsDragStartMessage(name),
                scene._handle_transform_controls_drag_start)  # fmt: skip
        for k in range(1, 6):
            at = tuple(float(c) * SCALE for c in start + np.array([0.3 * k, 0.0, 0.0]))
            browser(_messages.TransformControlsUpdateMessage(name, (1.0, 0.0, 0.0, 0.0), at),
                    scene._handle_transform_controls_updates)  # fmt: skip
            time.sleep(0.004)
        browser(_messages.TransformControlsDragEndMessage(name),
                scene._handle_transform_controls_drag_end)  # fmt: skip
        last = start + np.array([1.5, 0.0, 0.0])
        deadline = time.time() + 20
        while not np.allclose(studio.state.shape.points[vertex], last) and time.time() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)  # any late callback has run
        assert np.allclose(studio.state.shape.points[vertex], last)
        assert np.allclose(np.array(studio.shape.handles[vertex].position) / SCALE, last)
        assert len(studio.state.undo_stack) == 1, "one drag, one step to undo"


def test_a_slider_ends_where_the_browser_last_put_it(tmp_path):
    with _studio(_egg(tmp_path)) as studio:
        studio.select("t9")
        slider = studio.shape.sliders["lengthen"]
        pool = studio.server._thread_executor
        for value in (1.06, 1.12, 1.18, 1.24, 1.30):  # as viser's GUI update handler does it
            slider._impl.value = value
            for callback in slider._impl.update_cb:
                pool.submit(callback, None)
            time.sleep(0.004)
        deadline = time.time() + 20
        edits = lambda: studio.state.current.shape.edits  # noqa: E731
        while time.time() < deadline and (not edits() or edits()[-1].by != 1.30):
            time.sleep(0.05)
        time.sleep(0.5)
        assert edits()[-1].op == "lengthen" and edits()[-1].by == 1.30
        assert slider.value == 1.30
        assert len(studio.state.undo_stack) == 1


def test_a_new_direction_keeps_the_shear_made_so_far(tmp_path):
    with _studio(_egg(tmp_path)) as studio:
        studio.select("t9")
        shape = studio.shape
        shape.sliders["shear"].value = 4.0
        shape.direction.value = "through"
        assert shape.sliders["shear"].value == 0.0, "the shear made so far is kept"
        shape.sliders["shear"].value = 2.0
        ops = [(e.op, e.by, e.direction) for e in studio.state.current.shape.edits][-2:]
        assert ops == [("shear", 4.0, "across"), ("shear", 2.0, "through")]
        assert len(studio.state.undo_stack) == 2


def test_a_cover_follows_the_part_a_rule_relabels_and_is_redrawn(tmp_path):
    egg, _ = load_design(ROOT / "examples" / "egg.json")
    k = next(i for i, s in enumerate(egg.steps) if s.rule == "Rf12" and s.at == "Q8")
    with _studio(StudioState(Snapshot(derive(egg.grammar, egg.steps[:k])))) as studio:
        studio.select("Q8")
        touch, grammar = studio.touch, studio.grammar
        touch.cover_name.value = "tip"
        assert studio.do(touch.add_cover), studio.message.content
        before = touch.shown[0].mesh.loop_count
        studio.select("Q8")
        grammar.rule_choice.value = next(o for o in grammar.rule_choice.options
                                         if o.startswith("Rf12"))  # fmt: skip
        assert "remakes cover tip" in grammar.preview_text.content
        studio.do(grammar.apply)
        assert "cover tip now starts at a8" in studio.message.content
        [cover] = studio.state.current.sensors.covers
        assert cover.start == "a8"
        assert touch.shown[0].mesh.loop_count > before, "the cover shown is the remade one"


def test_a_file_whose_shape_cannot_be_made_is_refused_and_the_design_kept(tmp_path):
    bad = json.loads((ROOT / "examples" / "egg.json").read_text())
    bad["shape"]["cage"]["a8"][0][0] += 0.1  # no longer shared with j7's cage
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with _studio(_egg(tmp_path)) as studio:
        studio.path_text.value = str(tmp_path / "bad.json")
        before = studio.state.current
        studio.do(studio._reopen)
        assert "bad.json: $.shape.cage.a8" in studio.message.content
        assert studio.state.current is before


def test_open_over_unsaved_work_asks_first(tmp_path):
    with _studio(_egg(tmp_path)) as studio:
        studio.select("t9")
        studio.shape.sliders["lengthen"].value = 1.1
        shutil.copy(ROOT / "examples" / "scissors.json", tmp_path / "scissors.json")
        studio.path_text.value = str(tmp_path / "scissors.json")
        studio.do(studio._reopen)
        assert "unsaved changes" in studio.message.content
        assert studio.state.undo_stack, "nothing lost"
        studio.do(studio._reopen)  # asked again: open it
        assert studio.message.content.startswith("opened")
        assert studio.state.path == tmp_path / "scissors.json"


def test_errors_that_are_not_refusals_are_shown_too(tmp_path):
    with _studio(_egg(tmp_path)) as studio:
        (tmp_path / "a-file").write_text("")
        studio.make.folder.value = str(tmp_path / "a-file" / "out")
        studio.do(studio.make.export, locked=False)  # checked before anything is built
        assert studio.message.content.startswith("**Refused:**")
        assert "a-file is a file, not a folder" in studio.message.content
        assert not studio.make.progress.visible
        studio.path_text.value = str(tmp_path / "bad\0name.json")
        studio.do(studio._save)
        assert studio.message.content.startswith("**Failed:**")


def test_a_preview_that_draws_nothing_is_worked_out_again_after_a_shape_edit():
    wing, _ = load_design(ROOT / "examples" / "wing_screw.json")
    with _studio(StudioState(Snapshot(derive(wing.grammar, wing.steps[:-1])))) as studio:
        cell = next(n.name for n in studio.state.current.design.nodes.values() if n.cell)
        studio.select(cell)
        grammar = studio.grammar
        assert grammar.preview_text.content == "Preview: closes the palm."
        assert not grammar.preview_handles
        studio.shape.show_handles.value = True
        vertex = max(studio.shape.handles)
        studio.shape.drag(vertex, studio.state.shape.points[vertex] * 1.002)
        assert "shape move" in studio.message.content, studio.message.content
        assert grammar.drawn[0] is not studio.state.current, "shown for the shape before"
        deadline = time.time() + 10
        while grammar.drawn[0] is not studio.state.current and time.time() < deadline:
            time.sleep(0.05)
        assert grammar.drawn[0] is studio.state.current, "worked out again once it paused"


def test_a_move_of_a_micrometre_at_a_joint_is_saved_and_reopens(tmp_path):
    from handloom.shape.edits import Edit

    state = _egg(tmp_path)
    assembly = state.assembly
    j7, a8 = assembly.design.node("j7").id, assembly.design.node("a8").id
    shared = sorted(set(assembly.cage.index[j7].tolist()) & set(assembly.cage.index[a8].tolist()))
    vertex = shared[0]
    to = state.shape.points[vertex] + np.array([0.0, 0.0015, 0.0])
    state.edit_shape(Edit(op="move", vertex=vertex, to=tuple(float(c) for c in to)))
    state.save()
    again = StudioState.open(tmp_path / "egg.json")  # every moved part's cage was written
    assert np.allclose(again.shape.points, state.shape.points, rtol=0, atol=1e-4)


def test_save_after_a_refused_open_saves_the_design_to_its_own_file(tmp_path):
    with _studio(_egg(tmp_path)) as studio:
        studio.select("t9")
        studio.shape.sliders["lengthen"].value = 1.1
        other = tmp_path / "scissors.json"
        shutil.copy(ROOT / "examples" / "scissors.json", other)
        before = other.read_bytes()
        studio.path_text.value = str(other)
        studio.do(studio._reopen)
        assert "press Save to save it to" in studio.message.content
        studio.do(studio._save)
        assert other.read_bytes() == before, "the file to open is not overwritten"
        assert not studio.state.dirty and studio.state.path == tmp_path / "egg.json"
        studio.do(studio._reopen)
        assert studio.state.path == other


def test_a_cover_named_by_a_bare_number_is_stored_by_its_name(tmp_path):
    from handloom.design_file import CoverRecord

    state = _egg(tmp_path)
    state.add_cover(
        CoverRecord.model_validate({"name": "extra", "start": "7", "end": "8", "sides": ["palmar"]})
    )
    state.save()
    _, record = load_design(tmp_path / "egg.json")
    extra = next(c for c in record.sensors.covers if c.name == "extra")
    assert (extra.start, extra.end) == ("j7", "a8")


def test_a_refusal_mid_gesture_keeps_the_value_sent_after_it(tmp_path):
    with _studio(_egg(tmp_path)) as studio:
        studio.select("t9")
        slider = studio.shape.sliders["shear"]
        pool = studio.server._thread_executor

        def browser(value: float) -> list:
            slider._impl.value = value
            return [pool.submit(callback, None) for callback in slider._impl.update_cb]

        for done in browser(8.0):
            done.result()
        refused = browser(30.0)  # a knife edge: refused
        time.sleep(0.003)
        last = browser(9.0)  # sent while 30 is being checked
        for done in refused + last:
            done.result()
        edit = studio.state.current.shape.edits[-1]
        assert (edit.op, edit.by) == ("shear", 9.0)
        assert slider.value == 9.0


def test_a_drag_is_one_step_however_long_it_pauses(tmp_path):
    """The phases come in order on viser's event loop; a drag ends when the handle is let
    go, not when it pauses, and only the newest pose is worked out."""
    from types import SimpleNamespace

    with _studio(_egg(tmp_path)) as studio:
        studio.select("t9")
        shape = studio.shape
        shape.show_handles.value = True
        vertex = sorted(shape.handles)[-1]
        handle = shape.handles[vertex]
        start = studio.state.shape.points[vertex].copy()
        callback = handle._impl_aux.update_cb[0]
        loop = studio.server.get_event_loop()

        def browser(phase: str, dx: float) -> None:
            handle._impl.position = (start + np.array([dx, 0, 0])) * SCALE  # as viser stores it
            event = SimpleNamespace(phase=phase, target=handle)
            asyncio.run_coroutine_threadsafe(callback(event), loop).result()

        browser("start", 0.0)
        for k in range(1, 4):
            browser("update", 0.5 * k)
            deadline = time.time() + 20
            while not np.allclose(studio.state.shape.points[vertex][0], start[0] + 0.5 * k):
                assert time.time() < deadline
                time.sleep(0.05)
            time.sleep(0.6)  # a pause longer than the one that used to end a drag
        browser("end", 1.5)
        deadline = time.time() + 20
        while shape.dragging is not None or studio.state._live is not None:
            assert time.time() < deadline
            time.sleep(0.05)
        assert len(studio.state.undo_stack) == 1, "one drag, one step"
        moves = [e for e in studio.state.current.shape.edits if e.op == "move"]
        base = [e for e in StudioState.open(ROOT / "examples" / "egg.json").current.shape.edits
                if e.op == "move"]  # fmt: skip
        assert len(moves) == len(base) + 1, "one move edit in the file"
        studio.do(studio.state.undo)
        assert np.allclose(np.array(shape.handles[vertex].position) / SCALE, start)


def test_a_second_click_on_apply_applies_nothing_unchosen():
    with _studio(StudioState.new()) as studio:
        studio.select("W0")
        grammar = studio.grammar
        assert studio.do(grammar.apply)
        assert not studio.do(grammar.apply), "the list asks for the next rule"
        assert len(studio.state.current.design.steps) == 1
        assert studio.selected == "W0"


def test_the_selection_follows_the_part_a_rule_relabels(tmp_path):
    egg, _ = load_design(ROOT / "examples" / "egg.json")
    k = next(i for i, s in enumerate(egg.steps) if s.rule == "Rf12" and s.at == "Q8")
    with _studio(StudioState(Snapshot(derive(egg.grammar, egg.steps[:k])))) as studio:
        studio.select("Q8")
        grammar = studio.grammar
        grammar.rule_choice.value = next(o for o in grammar.rule_choice.options
                                         if o.startswith("Rf12"))  # fmt: skip
        studio.do(grammar.apply)
        assert studio.selected == "a8"
        studio.do(studio.state.undo)
        assert studio.selected == "Q8"


def test_a_new_design_has_nothing_to_save_until_it_changes():
    state = StudioState.new()
    assert not state.dirty
    state.apply(Step(rule="Rp1", at="W0", side="up"))
    assert state.dirty


def test_the_covers_kept_are_bounded(tmp_path):
    from handloom.knit.programs import KnitCache, knit_covers

    state = _egg(tmp_path)
    cache = KnitCache(limit=3)
    sensors = state.current.sensors
    for n in range(5):
        cover = sensors.covers[0].model_copy(update={"sensing": ((30, 20 + n),)})
        knit_covers(state.assembly, state.shape,
                    sensors.model_copy(update={"covers": (cover,)}), cache=cache)  # fmt: skip
    assert len(cache.covers) == 3 and len(cache.meshes) == 1
