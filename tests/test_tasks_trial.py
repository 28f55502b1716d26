"""A short real trial of the egg task in MuJoCo, through the command line: the paper's egg hand
picks the egg up, shakes it and puts it back without breaking it, its log is the schema the docs
give and agrees with the tactile processing, its plot is a real PNG, and a wrong hand (the wing
screw's single finger) is turned away with the reason."""

from __future__ import annotations

import json
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from handloom.cli import app
from handloom.tasks import egg
from handloom.tasks.hand_model import hand_files
from handloom.tasks.machine import shipped_machine_text
from handloom.tasks.registry import task
from handloom.tasks.tactile import TactileProcessor, patches

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
runner = CliRunner()


@pytest.fixture(scope="module")
def egg_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("egg-task")
    result = runner.invoke(app, [
        "task", "run", "egg", str(EXAMPLES / "egg.json"), "--log", str(out / "egg.h5"),
        "--plot", str(out / "egg.png"), "--json",
    ])  # fmt: skip
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


def test_the_run_reports_trials_successes_and_each_verdict(egg_run):
    _, report = egg_run
    assert report["task"] == "egg" and report["trials"] == 1
    assert report["successes"] == sum(v["success"] for v in report["verdicts"])
    verdict = report["verdicts"][0]
    assert verdict["seed"] == 0 and verdict["why"]
    assert verdict["states"][0] == "zero" and verdict["states"][-1] == "done"  # it succeeds


def test_the_paper_hand_picks_up_shakes_and_puts_back_the_egg_far_below_its_breaking_force(egg_run):
    _, report = egg_run
    verdict = report["verdicts"][0]
    assert verdict["success"], verdict["why"]
    assert verdict["states"] == ["zero", "approach", "settle", "close", "squeeze", "lift",
                                 "shake", "lower", "set_on_table", "set_down", "release",
                                 "retreat", "done"]  # fmt: skip
    peak = float(re.search(r"peak force ([\d.]+) N", verdict["why"]).group(1))
    assert 1.0 < peak < egg.BREAKING_FORCE / 2  # pressed enough to hold it, nowhere near 25 N


def test_the_log_has_the_community_fields_and_agrees_with_the_processing(egg_run):
    out, report = egg_run
    with h5py.File(out / "egg.h5") as f:
        assert list(f.attrs["trials"]) == ["seed_0"]
        trial = f["seed_0"]
        frames = trial["pressure"][()]
        n = len(frames)
        assert frames.shape == (n, 32, 32) and frames.dtype == np.uint16
        assert trial["frame_count"][()].tolist() == list(range(n))
        ts = trial["ts"][()]
        assert np.all(np.diff(ts) > 0)
        # a tick a frame at the board's rate, the first when the first frame has arrived
        step = 0.0005
        assert ts[0] == pytest.approx(2048 * 10 / 230_400, abs=step)
        np.testing.assert_allclose(np.diff(ts), 1 / 6.9, atol=1.01 * step)
        states = [trial.attrs["state_names"][i] for i in trial["state"][()]]
        assert states[0] == "zero" and states[-1] == report["verdicts"][0]["states"][-1]
        assert trial["object_pose"].shape == (n, 7) and trial["motor_goals"].shape[0] == n
        # what replaying it on the hand needs: every joint position, and where the mount was
        assert trial["qpos"].shape[0] == n and trial["mount_pose"].shape == (n, 7)
        np.testing.assert_allclose(np.linalg.norm(trial["mount_pose"][:, 3:], axis=1), 1.0)
        assert trial["hand_pose"].shape == (n, 7)
        np.testing.assert_allclose(np.linalg.norm(trial["hand_pose"][:, 3:], axis=1), 1.0)
        fingers = list(trial["p_max"].attrs["fingers"])
        logged = trial["p_max"][()]
        assert bool(trial.attrs["success"]) == report["verdicts"][0]["success"]
    # The logged p_max is what the paper's processing makes of the logged frames, the baseline
    # taken again from the frame after the machine enters a state that asks for it.
    sensor_map = hand_files(EXAMPLES / "egg.json", out / "hand").sensor_map
    processor = TactileProcessor(patches(sensor_map))
    assert [p.name for p in processor.patches] == fingers
    machine = task("egg").machine()
    again = []
    for i, frame in enumerate(frames):
        again.append(processor.process(frame))
        if i > 0 and states[i] != states[i - 1] and machine.states[states[i]].rezero:
            processor.rezero()
    assert any(machine.states[name].rezero for name in states)  # the replay checks one
    np.testing.assert_allclose(np.array(again), logged)
    assert logged.max() > 0  # the fingers felt something


def test_the_plot_is_a_picture(egg_run):
    out, _ = egg_run
    with Image.open(out / "egg.png") as picture:
        assert picture.size[0] > 600 and picture.size[1] > 300


def test_a_hand_with_one_finger_is_turned_away_from_the_egg_with_the_reason():
    result = runner.invoke(app, ["task", "run", "egg", str(EXAMPLES / "wing_screw.json"),
                                 "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["successes"] == 0
    assert re.search(r"state zero moves the motor k3; it has none$",
                     report["verdicts"][0]["why"])  # fmt: skip


def test_a_changed_machine_file_is_the_one_that_runs(tmp_path):
    text = shipped_machine_text("egg")
    mine = tmp_path / "mine.toml"
    # both thresholds that end the close out of reach
    never = re.sub(r"(?m)^(grasp|firm) = [\d.]+", r"\1 = 1000.0", text)
    mine.write_text(never, encoding="utf-8")
    result = runner.invoke(app, ["task", "run", "egg", str(EXAMPLES / "egg.json"),
                                 "--machine", str(mine), "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    verdict = json.loads(result.stdout)["verdicts"][0]
    assert not verdict["success"] and verdict["failed_state"] == "close"  # 1000 is never felt


def test_task_list_names_the_tasks_and_what_they_need():
    result = runner.invoke(app, ["task", "list", "--json"])
    assert result.exit_code == 0
    listed = {t["task"]: t for t in json.loads(result.stdout)}
    assert set(listed) == {"egg", "wing_screw", "water_bottle", "scissors"}
    # what the egg's machine waits for, said from the machine: two fingers, not the paper's four
    assert (
        "state close waits for both finger2 and finger3 over the grasp threshold"
        in (listed["egg"]["needs"])
    )
    assert "it moves the motors k3, k5" in listed["egg"]["needs"]
    assert (
        "one of lower-left, lower-right over the full threshold"
        in (listed["water_bottle"]["needs"])
    )
    # the read-out its trials run with: the authors' logged rate, each frame a transfer late
    for name, listing in listed.items():
        assert listing["frame_rate_hz"] == task(name).machine().frame_rate_hz == 6.9
        assert listing["frame_delay_s"] == pytest.approx(2048 * 10 / 230_400, abs=1e-6)
        assert listing["board"]["frame_bytes"] == 2048 and listing["board"]["baud"] == 230_400
        response = listing["response"]
        assert response["half_force_n"] * response["gain_per_n"] == response["full"]
        assert {"recovery_s", "creep", "creep_s", "ghosting"} <= set(response)
        assert set(listing["noise"]) == {"offset", "drift", "noise", "layer_shift"}


def test_an_unknown_task_is_named():
    result = runner.invoke(app, ["task", "run", "omelette", str(EXAMPLES / "egg.json")])
    assert result.exit_code == 1
    assert "no task 'omelette': the tasks are egg" in result.stderr
