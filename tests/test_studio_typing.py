"""Typed values in the Shape mode's boxes: applied on Enter (the form's submit) and only then,
checked as a number in the slider's range, refused in the Studio's own words, and a
refused value leaves the edit before it in place (in the document and in the saved file)."""

from __future__ import annotations

import json

import pytest

from handloom.studio.tab_view import TabView
from studio_helpers import egg_studio


@pytest.fixture
def egg(tmp_path):
    yield from egg_studio(tmp_path)


def _type(studio: TabView, op: str, text: str) -> None:
    """Type ``text`` into ``op``'s box one keystroke at a time (as the browser sends it), then
    press Enter."""
    for end in range(1, len(text) + 1) if text else (0,):  # "": the box emptied
        studio.shape.boxes[op].value = text[:end]
    studio.do(studio.shape.apply_typed)


def _saved_lengthen(studio: TabView) -> list[float]:
    studio.do(studio.state.save)
    record = json.loads(studio.state.path.read_text())
    return [e["by"] for e in record["shape"]["edits"] if e["op"] == "lengthen"]


def test_a_refused_value_keeps_the_edit_before_it(egg):
    shape = egg.shape
    egg.select("t16")
    shape.sliders["lengthen"].value = 0.92  # the slider moved to 0.92
    assert shape.boxes["lengthen"].value == "0.92", "the box follows the slider"
    steps = len(egg.state.undo_stack)
    for bad, said in (("100", "from 0.5 to 2: 100 is outside"), ("abc", "“abc” is not a number"),
                      ("1e9", "1e9 is outside"), ("1.5.2", "“1.5.2” is not a number"),
                      ("nan", "nan is outside"), ("", "type a number")):  # fmt: skip
        _type(egg, "lengthen", bad)
        message = egg.message.content
        assert said in message and "the shape keeps lengthen 0.92" in message, message
        assert "--" not in message, "the Studio's words, not the command line's"
        assert shape.boxes["lengthen"].value == "0.92", "the box shows what the shape keeps"
        assert shape.sliders["lengthen"].value == 0.92
    assert len(egg.state.undo_stack) == steps
    assert _saved_lengthen(egg)[-1] == 0.92, "the file keeps the last good value"


def test_a_typed_value_applies_on_enter_only(egg):
    shape, state = egg.shape, egg.state
    egg.select("t16")
    before = state.current
    for end in range(1, 4):
        shape.boxes["lengthen"].value = "1.3"[:end]  # "1", "1.", "1.3": none applied yet
    assert state.current is before, "keystrokes are not edits"
    egg.do(shape.apply_typed)  # Enter
    assert "shape lengthen" in egg.message.content
    assert shape.sliders["lengthen"].value == 1.3 and _saved_lengthen(egg)[-1] == 1.3
    assert len(state.undo_stack) == 1
    egg.do(state.undo)
    assert state.current.shape == before.shape


def test_a_value_typed_slowly_and_left_waits_for_enter(egg):
    """Issue 28's first case: 1.4 entered, then 1e9 typed a key every 2 s: nothing is applied
    while it is typed, and on Enter the refusal keeps the 1.4."""
    import time

    shape = egg.shape
    egg.select("t12")
    _type(egg, "lengthen", "1.4")
    assert shape.sliders["lengthen"].value == 1.4
    steps = len(egg.state.undo_stack)
    for end in range(1, 4):
        shape.boxes["lengthen"].value = "1e9"[:end]  # "1" is a value in range: not applied
        time.sleep(2.0)  # a slow typist (the Studio once applied a value after a 1.5 s pause)
        assert shape.sliders["lengthen"].value == 1.4 and len(egg.state.undo_stack) == steps
        assert shape.boxes["lengthen"].value == "1e9"[:end], "the box keeps what is typed"
    assert not egg.do(shape.apply_typed)  # Enter
    assert "1e9 is outside that; the shape keeps lengthen 1.4" in egg.message.content
    assert shape.sliders["lengthen"].value == 1.4 and shape.boxes["lengthen"].value == "1.4"
    assert _saved_lengthen(egg)[-1] == 1.4
