"""The wing-screw task in real MuJoCo: the thread sinks the screw by its pitch and holds it when
nothing pushes, the paper's hand screws it in and stops when its finger feels it tight, and the
judge turns away a loose screw and a wrist turned past its range."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handloom.tasks import wing_screw
from handloom.tasks.hand_model import hand_files
from handloom.tasks.machine import parse_machine, shipped_machine_text
from handloom.tasks.registry import task
from handloom.tasks.scene import TrialRecord
from handloom.tasks.trial import run_trial

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def hand(tmp_path_factory):
    return hand_files(EXAMPLES / "wing_screw.json", tmp_path_factory.mktemp("wing-hand"))


def _scene(hand, seed=0):
    spec = mujoco.MjSpec.from_file(str(hand.xml))
    scene = wing_screw.build(spec, hand.info, np.random.default_rng(seed))
    model = spec.compile()
    data = mujoco.MjData(model)
    data.mocap_pos[0] = [0.0, 0.0, 0.5]  # the hand far above, touching nothing
    mujoco.mj_forward(model, data)
    return scene, model, data


def _run(model, data, scene, seconds, torque=0.0):
    dof = int(model.joint("screw-turn").dofadr[0])
    for _ in range(round(seconds / model.opt.timestep)):
        data.qfrc_applied[dof] = torque
        mujoco.mj_step(model, data)
        scene.monitor(data)


def test_the_thread_sinks_the_screw_by_its_pitch_and_holds_it_untouched(hand):
    scene, model, data = _scene(hand)
    start = data.body("screw").xpos.copy()
    _run(model, data, scene, 1.0)  # nothing pushes: gravity alone must not turn it
    assert abs(scene.monitor.turned) < math.radians(0.5)
    _run(model, data, scene, 1.0, torque=0.8 * wing_screw.RUNNING_TORQUE)
    assert scene.monitor.turned < math.radians(3)  # less than its friction barely creeps it
    _run(model, data, scene, 1.0, torque=3 * wing_screw.RUNNING_TORQUE)
    turned = float(data.joint("screw-turn").qpos[0])
    assert turned > math.pi  # more than its friction turns it, clockwise seen from above
    sunk = start[2] - float(data.body("screw").xpos[2])
    assert sunk == pytest.approx(wing_screw.PITCH * turned / (2 * math.pi), rel=0.03)


def test_the_friction_rises_once_the_head_seats():
    seat = 2 * math.pi * 3
    stiffness = 1.0  # N·m a radian
    assert wing_screw.torque_at(0.0, seat, stiffness) == wing_screw.torque_at(seat, seat, stiffness)
    assert wing_screw.torque_at(seat, seat, stiffness) == pytest.approx(wing_screw.RUNNING_TORQUE)
    assert wing_screw.torque_at(seat + 0.5, seat, stiffness) == pytest.approx(
        wing_screw.RUNNING_TORQUE + 0.5
    )


def test_the_shipped_scene_is_as_wide_as_the_issue_asks_and_its_seat_stiff():
    """The hole ±5 mm, the wings anywhere in the half turn (the head is two-fold symmetric),
    mass ±20 %, friction ±30 %, noise up to twice; tight a few degrees past seated."""
    ranges = task("wing_screw").machine().scene
    for name in ("screw_dx_m", "screw_dy_m"):
        assert ranges[name][0] <= -0.005 and ranges[name][1] >= 0.005
    assert ranges["wing_ahead_deg"][0] <= 0.0 and ranges["wing_ahead_deg"][1] >= 180.0
    mass, friction = ranges["screw_mass_kg"], ranges["friction"]
    assert mass[1] / mass[0] >= 1.2 / 0.8 - 1e-9 and friction[1] / friction[0] >= 1.3 / 0.7 - 1e-9
    assert ranges["noise_scale"] == (1.0, 2.0)
    low, high = ranges["seat_tight_after_deg"]
    assert 1.0 <= low < high <= 6.0  # a stiff seat, drawn
    # Drawn as the scene does, tight after that turn and over-tightened a few degrees later.
    for to_tight in (low, high):
        stiffness = (wing_screw.TIGHT_TORQUE - wing_screw.RUNNING_TORQUE) / math.radians(to_tight)
        tight = wing_screw.torque_at(math.radians(to_tight), 0.0, stiffness)
        assert tight == pytest.approx(wing_screw.TIGHT_TORQUE)
        over = (wing_screw.OVER_TORQUE - wing_screw.RUNNING_TORQUE) / stiffness
        assert math.degrees(over) < 25.0


def test_the_paper_hand_screws_it_in_and_stops_when_it_feels_it_tight(hand):
    result = run_trial(task("wing_screw"), hand, seed=0)
    assert result.verdict.success, result.verdict.why
    states = [s for _, s in result.transitions]
    assert states[:4] == ["zero", "lower1", "turn1", "return1"]
    assert states[-2:] == ["tightened", "done"]
    strokes = sum(1 for s in states if s.startswith("lower"))
    returns = sum(1 for s in states if s.startswith("return"))
    assert strokes >= 5 and returns == strokes - 1  # half a turn at a time
    # Measured here, not read from the verdict: the screw turned past its seat and sank by the
    # thread's pitch; the wrist never spanned more than a turn.
    turns = result.values["screw_turns_to_seat"]
    sunk = result.object_pose[0, 2] - result.object_pose[-1, 2]
    assert sunk == pytest.approx(wing_screw.PITCH * turns, rel=0.05)
    flange = np.array([t.flange for t in result.ticks])
    wrist = np.degrees(wing_screw.wrist_angles(flange))
    assert 180 <= wrist.max() - wrist.min() <= wing_screw.WRIST_SPAN_DEG
    # It stopped because the finger felt the threshold, while turning.
    p_max = np.array([t.p_max[0] for t in result.ticks])
    at = [t.state for t in result.ticks].index("tightened")
    assert p_max[at] >= result.thresholds["tight"] > p_max[: at - 5].max()


def test_a_machine_that_stops_at_the_noise_is_judged_loose(hand):
    text = shipped_machine_text("wing_screw")
    assert "seated = 40.0" in text and "tight = 100.0" in text and "bump = 100.0" in text
    for name, value in (("seated", "40.0"), ("tight", "100.0"), ("bump", "100.0")):
        text = text.replace(f"{name} = {value}", f"{name} = 4.0")
    machine = parse_machine(text, "loose.toml")
    result = run_trial(task("wing_screw"), hand, seed=1, machine=machine)
    assert not result.verdict.success
    assert "the screw is not seated" in result.verdict.why


def _record(wrist_deg):
    base = Rotation.from_euler("x", -90, degrees=True)
    turns = base * Rotation.from_euler("y", np.asarray(wrist_deg)[:, None], degrees=True)
    x, y, z, w = turns.as_quat().T
    flange = np.column_stack([np.zeros((len(wrist_deg), 3)), w, x, y, z])
    n = len(wrist_deg)
    return TrialRecord(np.arange(n) / 11.0, ["turn"] * n, np.zeros((n, 7)), flange,
                       np.zeros((n, 1)), "success", "")  # fmt: skip


def test_the_judge_turns_away_a_wrist_past_its_range_and_a_loose_screw(hand):
    scene, _, _ = _scene(hand)
    past = scene.judge(_record(np.linspace(0, 400, 60)))
    assert not past.success and "past its range" in past.why and "400°" in past.why
    within = scene.judge(_record(np.linspace(-20, 180, 30)))
    assert not within.success and "not seated" in within.why


def test_the_shipped_machine_turns_no_leg_the_ambiguous_half_turn():
    machine = task("wing_screw").machine()
    angles = {name: w.wrist_deg for name, w in machine.waypoints.items()}
    assert max(angles.values()) - min(angles.values()) <= wing_screw.WRIST_SPAN_DEG
    for state in machine.states.values():
        for a, b in zip(state.wrist, state.wrist[1:], strict=False):
            assert abs(angles[a] - angles[b]) < 180  # a leg is interpolated the short way


def test_the_shipped_arcs_put_the_wrists_axis_4_mm_off_the_screws_on_the_fingers_side():
    """As the 24 waypoints written out by hand before the arcs did (to 0.01 mm)."""
    waypoints = task("wing_screw").machine().waypoints
    for kind, height in (("up", 0.0525), ("down", 0.0175)):
        for angle in (-40, 60, 180):
            a = math.radians(angle)
            expected = (-0.004 * math.cos(a), 0.004 * math.sin(a), height)
            assert waypoints[f"{kind}_{angle}"].position == pytest.approx(expected, abs=1e-9)
    assert waypoints["down_80"].position == pytest.approx((-0.00069, 0.00394, 0.0175), abs=1e-5)
