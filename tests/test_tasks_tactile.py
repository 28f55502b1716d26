"""The paper's processing of touch readings, on frames made by hand."""

from __future__ import annotations

import numpy as np
import pytest

from handloom.tasks.tactile import TactileError, TactileProcessor, patches

MAP = {
    "covers": [{"name": "index"}, {"name": "thumb"}, {"name": "palm"}],
    "points": [
        {"cover": "index", "row_channel": 0, "column_channel": 0},
        {"cover": "index", "row_channel": 1, "column_channel": 0},
        {"cover": "thumb", "row_channel": 2, "column_channel": 1},
        {"cover": "thumb", "row_channel": 2, "column_channel": 2},
    ],
}


def test_patches_are_the_covers_of_the_sensor_map_with_their_channels():
    found = patches(MAP)
    assert [p.name for p in found] == ["index", "thumb"]  # a cover without points feels nothing
    assert list(zip(found[0].rows, found[0].columns, strict=True)) == [(0, 0), (1, 0)]
    assert list(zip(found[1].rows, found[1].columns, strict=True)) == [(2, 1), (2, 2)]


def test_zero_mean_on_the_first_frames_then_clip_then_each_fingers_maximum():
    processor = TactileProcessor(patches(MAP), baseline_frames=3)
    base = np.zeros((4, 4), dtype=np.uint16)
    base[0, 0], base[1, 0], base[2, 1], base[2, 2] = 10, 20, 30, 40
    rng = np.random.default_rng(1)
    wobble = [base + rng.integers(0, 3, (4, 4)).astype(np.uint16) for _ in range(3)]
    for frame in wobble:
        assert not processor.ready
        assert processor.process(frame).tolist() == [0.0, 0.0]  # still taking the baseline
    assert processor.ready
    zero = np.mean(np.stack(wobble).astype(float), axis=0)
    pressed = base.copy()
    pressed[1, 0] += 50  # the index's second point
    pressed[2, 1] = 0  # a shift of the fabric: below its baseline, clipped
    pressed[2, 2] += 7
    p_max = processor.process(pressed)
    assert p_max[0] == pytest.approx(max(pressed[0, 0] - zero[0, 0], pressed[1, 0] - zero[1, 0]))
    assert p_max[1] == pytest.approx(max(0.0, pressed[2, 2] - zero[2, 2]))
    untouched = processor.process(np.zeros((4, 4), dtype=np.uint16))
    assert untouched.tolist() == [0.0, 0.0]  # every point below its baseline: clipped at 0


def test_a_frame_too_small_for_the_map_and_a_map_without_points_are_named():
    processor = TactileProcessor(patches(MAP), baseline_frames=1)
    with pytest.raises(TactileError, match=r"finger thumb: channel \(2, 2\) is outside the 2 × 2"):
        processor.process(np.zeros((2, 2)))
    with pytest.raises(TactileError, match="no sensing points"):
        patches({"covers": [{"name": "a"}], "points": []})
    with pytest.raises(TactileError, match=r"points\[0\] is on cover 'b'"):
        patches({"covers": [{"name": "a"}], "points": [
            {"cover": "b", "row_channel": 0, "column_channel": 0}]})  # fmt: skip
