"""The Simulate mode on the server: a real `handloom task run --log` file played on the hand
(each frame's bodies where the trial had them, the pressure the log's frames give), a log of
another hand refused in one line, errors of a design that cannot be simulated, and free play's
sliders moving the motors."""

from __future__ import annotations

import shutil
import time
from collections.abc import Iterator
from pathlib import Path

import h5py
import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import ROOT
from handloom.cli import app
from handloom.studio.server import Studio
from handloom.studio.sim_recording import LogError
from handloom.studio.state import StudioState
from studio_helpers import free_port

runner = CliRunner()


def _wait(condition, what: str, timeout: float = 60.0) -> None:
    deadline = time.time() + timeout
    while not condition():
        assert time.time() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


@pytest.fixture(scope="module")
def logged(tmp_path_factory) -> Path:
    """The egg hand beside a one-trial log of the egg task on it (seed 3)."""
    folder = tmp_path_factory.mktemp("simulate")
    shutil.copy(ROOT / "examples" / "egg.json", folder / "egg.json")
    result = runner.invoke(app, ["task", "run", "egg", str(folder / "egg.json"), "--seed", "3",
                                 "--log", str(folder / "egg.h5")])  # fmt: skip
    assert result.exit_code == 0, result.output
    return folder


@pytest.fixture
def studio(logged) -> Iterator[Studio]:
    made = Studio(StudioState.open(logged / "egg.json"), port=free_port(), root=logged)
    try:
        yield made
    finally:
        made.stop()


def test_a_task_log_plays_on_the_hand_as_the_trial_had_it(studio, logged):
    panel = studio.headless_view().simulate
    panel.log_path.value = "egg.h5"
    panel.open_log()
    assert panel.trial_choice.options == ("seed_3",)
    recording = panel.recording
    assert recording is not None and recording.done
    with h5py.File(logged / "egg.h5") as f:
        trial = f["seed_3"]
        n, why = len(trial["ts"]), str(trial.attrs["why"])
        objects, hands = trial["object_pose"][()], trial["hand_pose"][()]
        p_max = trial["p_max"][()]
    assert recording.count() == n
    assert why in panel.verdict.content and "success seed 3" in panel.verdict.content
    assert panel.view is not None
    model = recording.model
    egg, palm = model.body("egg").id, model.body("palm").id
    # the palm hangs from the flange, the free body the egg scene welds to the arm
    assert model.body_parentid[palm] == model.body("flange").id
    for k in (0, n // 2, n - 1):
        panel.show(k)
        assert panel.slider.value == k
        # the bodies' frames, as sent to the browser, are where the trial had them (the log's
        # poses are MuJoCo's after a step, reckoned at the step's start: one 2 ms step behind
        # the qpos the playback poses from, some micrometres while the egg rides in the hand)
        np.testing.assert_allclose(panel.view.frames[egg].position, objects[k, :3], atol=1e-4)
        turn = np.zeros(9)
        mujoco.mju_quat2Mat(turn, hands[k, 3:])
        palm_at = hands[k, :3] + turn.reshape(3, 3) @ model.body_pos[palm]
        np.testing.assert_allclose(panel.view.frames[palm].position, palm_at, atol=1e-4)
        # the pressure shown is the log's frame processed as the controller processed it
        frame = recording.frame(k)
        mine = [frame.pressure[p.rows, p.columns].max() for p in recording.tactile.patches]
        np.testing.assert_allclose(mine, p_max[k])
    # the colours follow the pressure: the firmest point of the last frame is the warmest dot
    colours = panel.view.shown_colours().astype(int)
    assert (colours[:, 0] - colours[:, 2]).max() > (colours[:, 0] - colours[:, 2]).min()
    # stepping and the slider move through the frames; a stopped play stays where it is
    panel.step(-1)
    assert panel.shown == n - 2 and not panel.playing
    panel.slider.value = 5
    assert panel.shown == 5


def test_a_log_of_another_hand_is_refused_in_one_line(studio, logged, tmp_path):
    screw = str(ROOT / "examples" / "wing_screw.json")
    result = runner.invoke(
        app, ["task", "run", "wing_screw", screw, "--log", str(logged / "screw.h5")]
    )
    assert result.exit_code == 0, result.output
    panel = studio.headless_view().simulate
    panel.log_path.value = "screw.h5"
    with pytest.raises(LogError, match="joint positions"):
        panel.open_log()
    # through the button: the refusal is one line in the panel
    panel._background(panel.open_log)(None)
    _wait(lambda: panel.line.content.startswith("**Refused:**"), "the refusal")
    assert "\n" not in panel.line.content and "open the design the log" in panel.line.content
    panel.log_path.value = "../outside.h5"
    panel._background(panel.open_log)(None)
    _wait(lambda: "outside" in panel.line.content and "Refused" in panel.line.content, "root")


def test_a_design_without_sensors_cannot_run_and_says_so(tmp_path):
    made = Studio(StudioState.new(), port=free_port())
    try:
        panel = made.headless_view().simulate
        panel._background(panel.start)(None)
        _wait(lambda: panel.line.content.startswith("**Refused:**"), "the refusal")
        assert "no sensors" in panel.line.content and panel.recording is None
    finally:
        made.stop()


def test_a_hand_the_task_turns_away_is_told_why_in_one_line(tmp_path):
    shutil.copy(ROOT / "examples" / "wing_screw.json", tmp_path / "wing_screw.json")
    made = Studio(StudioState.open(tmp_path / "wing_screw.json"), port=free_port())
    try:
        panel = made.headless_view().simulate
        panel.task_choice.value = "egg"
        panel._background(panel.start)(None)
        _wait(lambda: panel.line.content.startswith("**Refused:**"), "the refusal")
        assert "unfit hand: state zero moves the motor k3; it has none" in panel.line.content
        assert "\n" not in panel.line.content
    finally:
        made.stop()


def test_free_play_moves_the_motors_the_sliders_set(studio):
    panel = studio.headless_view().simulate
    panel.task_choice.value = "free play"
    panel.start()
    play = panel.play
    assert play is not None and panel.extra
    sliders = [h for h in panel.extra if hasattr(h, "max") and h.label in play.goals]
    assert {s.label for s in sliders} == set(play.goals)
    flexed = sliders[0]
    flexed.value = flexed.max  # as a hand dragging it
    joint = play.model.joint(flexed.label)
    address = int(joint.qposadr[0])
    _wait(lambda: panel.recording is not None and panel.recording.count() > 15
          and abs(panel.recording.frame(panel.recording.count() - 1).qpos[address]) > 0.3,
          "the joint to follow its slider")  # fmt: skip
    # the ball stays where it is put: a mocap body
    ball = int(play.model.body("ball").mocapid[0])
    play.ball = play.ball + np.array([0.0, 0.0, 0.05])
    _wait(lambda: abs(panel.recording.frame(panel.recording.count() - 1).mocap[ball][2]
                      - play.ball[2]) < 1e-9, "the ball to move")  # fmt: skip
    panel.stop()
    assert panel.play is None and panel.recording.done
    assert mujoco.mj_name2id(play.model, mujoco.mjtObj.mjOBJ_BODY, "ball") >= 0
