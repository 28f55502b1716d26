"""The scissors task: its machine, the cut modelled on the scissors' hinge (paper is cut through,
acrylic stops the blades), the paper hand going into the scissors, and a wrong hand."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from handloom.cli import app
from handloom.tasks.hand_model import hand_files
from handloom.tasks.machine import Machine, parse_machine, shipped_machine, shipped_machine_text
from handloom.tasks.registry import task
from handloom.tasks.scene import scene_ranges
from handloom.tasks.scissors_cut import ACRYLIC_CUT_FORCE, CutWatch, SheetState
from handloom.tasks.scissors_model import (
    ACRYLIC_THICKNESS,
    BAR,
    BLADE_LENGTH,
    FINGER_HALF,
    FIRST_PAIR,
    FRICTION,
    OPEN_ANGLE,
    PAPER_THICKNESS,
    Pair,
    Sheet,
    add_scissors,
)
from handloom.tasks.trial import run_trial

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
runner = CliRunner()


def test_the_machine_follows_the_paper_state_by_state():
    machine = shipped_machine("scissors")
    order, state = [], machine.start
    while machine.states[state].end is None:
        order.append(state)
        state = machine.states[state].next[0].to
    # Don: extend, the scissors put on, spread, flex the distal joints, lift and feel the handle
    # (the thumb shuts the pair); cut: open, forward, close until the threshold; the same on the
    # acrylic.
    assert order == [
        "zero", "don", "spread", "grip", "lift", "feel", "open", "to_paper", "forward_paper",
        "cut_paper", "paper_done", "to_acrylic", "forward_acrylic", "cut_acrylic",
        "acrylic_done",
    ]  # fmt: skip
    assert machine.states["spread"].motors.keys() == {"spread"}
    assert machine.states["grip"].motors.keys() == {"flex_distal"}
    assert machine.states["open"].motors == {"flex_proximal": 0.0}  # the thumb spreads
    cut = machine.states["cut_paper"]
    assert cut.ramp.keys() == {"flex_proximal"} and cut.next[0].threshold == "cut"
    feel = machine.states["feel"]
    assert feel.next[0].threshold == "held" and machine.states[feel.next[1].to].end == "failure"
    forward = np.subtract(machine.waypoints["paper_in"].position,
                          machine.waypoints["paper_ready"].position)  # fmt: skip
    assert forward == pytest.approx([-0.10, 0, 0])  # the prescribed advance, palm first


def test_a_threshold_is_data():
    text = re.sub(r"(?m)^cut = [\d.]+", "cut = 12.5", shipped_machine_text("scissors"))
    assert parse_machine(text, "mine.toml").thresholds["cut"] == 12.5


def _scissors_alone(sheet: Sheet, pair: Pair = FIRST_PAIR
                    ) -> tuple[mujoco.MjModel, mujoco.MjData, CutWatch]:  # fmt: skip
    """The scissors held still in the air with a sheet between their blades, the hinge driven
    shut by a torque as a thumb would."""
    spec = mujoco.MjSpec()
    spec.option.gravity = [0, 0, 0]
    spec.compiler.degree = False  # as the hand's MJCF: radians
    spec.option.timestep = 0.0005  # as the hand's
    add_scissors(spec, np.zeros(3), pair)
    spec.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD, name1="scissors", objtype=mujoco.mjtObj.mjOBJ_BODY
    )  # held where they are
    far = {"paper": Sheet("paper", -9.0, 9.0, (-1, 1), PAPER_THICKNESS),
           "acrylic": Sheet("acrylic", -9.0, 9.0, (-1, 1), ACRYLIC_THICKNESS)}  # fmt: skip
    far[sheet.name] = sheet
    watch = CutWatch(SheetState(far["paper"]), SheetState(far["acrylic"]), pair.blade_length)
    model = spec.compile()
    return model, mujoco.MjData(model), watch


def _close(model: mujoco.MjModel, data: mujoco.MjData, watch: CutWatch, torque: float,
           gain: float = 5.0) -> None:  # fmt: skip
    """Shut the blades as a thumb does: a servo (``gain`` N·m a radian) whose goal moves at
    0.3 rad/s, its torque limited to ``torque`` (N·m)."""
    dof = int(model.joint("scissors_hinge").dofadr[0])
    adr = int(model.joint("scissors_hinge").qposadr[0])
    for step in range(8000):  # 4 s
        watch(data)
        goal = max(-OPEN_ANGLE - 0.1, -0.3 * step * model.opt.timestep)
        push = gain * (goal - data.qpos[adr]) - 0.05 * data.qvel[dof]
        data.qfrc_applied[dof] += float(np.clip(push, -torque, torque))
        mujoco.mj_step(model, data)


def test_paper_between_the_blades_is_cut_through():
    paper = Sheet("paper", -0.03, -0.0015, (-0.05, 0.05), PAPER_THICKNESS)
    model, data, watch = _scissors_alone(paper)
    _close(model, data, watch, torque=0.5)  # 0.5 N·m, more than paper's 2 N at the tip
    assert watch.paper.engaged and watch.paper.through
    assert watch.paper.reach == BLADE_LENGTH
    assert watch.lowest_angle < 0.01  # closed


def test_a_short_pair_cuts_through_at_its_own_tips():
    paper = Sheet("paper", -0.03, -0.0015, (-0.05, 0.05), PAPER_THICKNESS)
    model, data, watch = _scissors_alone(paper, Pair(blade_length=0.09))
    _close(model, data, watch, torque=0.5)
    assert model.geom("lower_blade").size[0] == pytest.approx(0.09 / 2 - 0.004)
    assert watch.paper.through and watch.paper.reach == 0.09


def test_each_trial_draws_office_scissors_at_least_as_wide_as_the_issue():
    """Issue 24: mass ±20 %, friction ±30 %, placement ±5 mm, noise up to twice; and a range of
    pairs (blade length, handle holes, pivot), not one."""
    ranges = scene_ranges("scissors")
    low, high = ranges["scissors_mass_kg"]
    assert low <= 0.8 * (low + high) / 2 and high >= 1.2 * (low + high) / 2
    low, high = ranges["handle_friction"]
    assert low <= 0.7 * FRICTION + 1e-9 and high >= 1.3 * FRICTION - 1e-9
    low, high = ranges["pivot_friction_nm"]
    assert (
        low <= 0.7 * FIRST_PAIR.pivot_friction + 1e-9
        and high >= 1.3 * FIRST_PAIR.pivot_friction - 1e-9
    )
    for sheet in ("paper", "acrylic"):
        for axis in ("dx", "dy"):
            assert ranges[f"{sheet}_{axis}_m"] == pytest.approx((-0.005, 0.005))
    assert ranges["noise_scale"][1] >= 2.0
    for shape, least in [("blade_length_m", 0.02), ("ring_length_m", 0.005),
                         ("finger_play_m", 0.0004), ("thumb_play_m", 0.0004),
                         ("pivot_dx_m", 0.005), ("pivot_dy_m", 0.002)]:  # fmt: skip
        low, high = ranges[shape]
        assert high - low >= least - 1e-9, shape


def test_a_drawn_pair_is_built_to_its_shape_with_its_handles_on_the_hand():
    """The pair's holes and blades are its own; its pivot moves from the handles, which stay
    where the hand stands (the large hole's far end, the thumb's bosses)."""

    def built(pair: Pair) -> mujoco.MjModel:
        spec = mujoco.MjSpec()
        add_scissors(spec, np.zeros(3), pair)
        return spec.compile()

    first, other = FIRST_PAIR, Pair(blade_length=0.095, ring_length=0.07, finger_play=0.0008,
                                thumb_play=0.0007, pivot_dx=0.003, pivot_dy=-0.001)  # fmt: skip
    a, b = built(first), built(other)
    for model, pair in ((a, first), (b, other)):
        ends = model.geom("ring_end+1").pos[1] - model.geom("ring_end-1").pos[1]
        assert ends == pytest.approx(pair.ring_length + BAR)
        sides = model.geom("ring_side+1").pos[0] - model.geom("ring_side-1").pos[0]
        assert sides == pytest.approx(2 * (FINGER_HALF + pair.finger_play) + BAR)
        assert model.geom("lower_blade").size[0] == pytest.approx(pair.blade_length / 2 - 0.004)
        assert (
            model.dof_frictionloss[model.joint("scissors_hinge").dofadr[0]] == pair.pivot_friction
        )
    assert b.body("scissors").pos == pytest.approx([0.003, -0.001, 0.0])  # the pivot moved

    # The handles did not: the large hole's far end, and the bosses along the thumb (across it,
    # they stand off by the pair's own play). The upper half's body sits at the pivot.
    def world(model: mujoco.MjModel, geom: str) -> np.ndarray:
        return model.body("scissors").pos + model.geom(geom).pos

    assert world(b, "ring_end+1") == pytest.approx(world(a, "ring_end+1"), abs=1e-9)
    assert world(b, "thumb_pad0")[1:] == pytest.approx(world(a, "thumb_pad0")[1:], abs=1e-9)
    assert world(b, "thumb_pad0")[0] == pytest.approx(world(a, "thumb_pad0")[0] - 0.0004)


def test_a_weak_push_does_not_cut_paper_through():
    paper = Sheet("paper", -0.03, -0.0015, (-0.05, 0.05), PAPER_THICKNESS)
    model, data, watch = _scissors_alone(paper)
    _close(model, data, watch, torque=0.1)  # 0.1 N·m balances 2 N at 5 cm: stuck mid-cut
    assert watch.paper.engaged and not watch.paper.through
    assert 0.03 < watch.paper.reach < 0.06


def test_acrylic_stops_the_blades_below_its_cut_force():
    acrylic = Sheet("acrylic", -0.03, -0.0015, (-0.05, 0.05), ACRYLIC_THICKNESS)
    model, data, watch = _scissors_alone(acrylic)
    _close(model, data, watch, torque=1.0)  # 33 N at the sheet's edge, 3 cm out
    stop = np.arctan((0.0015 + ACRYLIC_THICKNESS) / 0.03)
    assert watch.acrylic.engaged and not watch.acrylic.cut
    assert watch.lowest_angle == pytest.approx(stop, abs=0.02)  # open on the sheet
    assert watch.acrylic.pressed < ACRYLIC_THICKNESS / 2
    assert 20 < watch.acrylic.peak_force < ACRYLIC_CUT_FORCE  # the thumb's push, borne by it
    assert watch.acrylic.pushed_s > 2.0  # pushed on for most of the 4 s


def test_a_push_past_its_cut_force_cuts_the_acrylic():
    acrylic = Sheet("acrylic", -0.03, -0.0015, (-0.05, 0.05), ACRYLIC_THICKNESS)
    model, data, watch = _scissors_alone(acrylic)
    _close(model, data, watch, torque=2.5, gain=50.0)  # up to 83 N at the sheet's edge
    assert watch.acrylic.cut
    assert watch.acrylic.peak_force > ACRYLIC_CUT_FORCE
    assert watch.lowest_angle < 0.01  # the blades bit through and shut


def test_a_sheet_outside_the_blades_is_not_touched():
    beside = Sheet("paper", -0.03, 0.01, (-0.05, 0.05), PAPER_THICKNESS)  # beyond the lower blade
    model, data, watch = _scissors_alone(beside)
    _close(model, data, watch, torque=0.5)
    assert not watch.paper.engaged and not watch.paper.through


@pytest.fixture(scope="module")
def scissors_hand(tmp_path_factory):
    return hand_files(EXAMPLES / "scissors.json", tmp_path_factory.mktemp("scissors-hand"))


def test_the_paper_hand_in_the_scissors_spreads_in_the_large_hole(scissors_hand):
    """A short real trial: the scissors put on and the spread, up to the grip. The pointer and
    the middle finger both press the large handle's ends (the first pair's 66 mm hole: in the
    longest drawn holes, 68-70 mm, the pointer's spread stops short of its end)."""
    full = shipped_machine("scissors")
    full = full.model_copy(update={"scene": {"ring_length_m": (0.066, 0.066)}})
    spread = full.states["spread"]
    short = {name: full.states[name] for name in ("zero", "don", "done")}
    short["spread"] = spread.model_copy(update={"next": (
        spread.next[0].model_copy(update={"to": "done"}),)})  # fmt: skip
    machine = full.model_copy(update={"states": short})
    touching: set[str] = set()

    def watch(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        for c in data.contact[: data.ncon]:
            names = {model.geom(int(g)).name for g in c.geom}
            ring = {n for n in names if n.startswith("ring_end")}
            if ring:
                touching.update(f"{r}:{model.body(int(model.geom_bodyid[g])).name}"
                                for r in ring for g in c.geom)  # fmt: skip

    result = run_trial(task("scissors"), scissors_hand, 0, machine=machine, watch=watch)
    assert [s for _, s in result.transitions][:3] == ["zero", "don", "spread"]
    assert "ring_end-1:segment-j16" in touching  # the pointer presses one end
    assert "ring_end+1:segment-j11" in touching  # the middle finger the other
    assert result.simulated_s < 5


def test_the_egg_hand_is_turned_away_from_the_scissors():
    result = runner.invoke(app, ["task", "run", "scissors", str(EXAMPLES / "egg.json"),
                                 "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    verdict = json.loads(result.stdout)["verdicts"][0]
    assert not verdict["success"]
    assert "flex_proximal motors; the hand has none" in verdict["why"]


def test_the_paper_hand_lifts_the_scissors_off_the_stand(scissors_hand):
    """A short real trial up to the lift: the flexed fingertips and the thumb's handle carry
    the scissors up with the hand."""
    full = shipped_machine("scissors")
    lift = full.states["lift"]
    short = {name: full.states[name] for name in ("zero", "don", "spread", "grip", "done")}
    short["lift"] = lift.model_copy(update={"next": (
        lift.next[0].model_copy(update={"to": "done"}),)})  # fmt: skip
    result = run_trial(task("scissors"), scissors_hand, 1, machine=full.model_copy(
        update={"states": short}))  # fmt: skip
    z = result.object_pose[:, 2]
    lifted = np.subtract(full.waypoints["lifted"].position, full.waypoints["donned"].position)
    assert z[-1] - z[0] > 0.8 * lifted[2]


def _through(full: Machine, path: list[str]) -> Machine:
    """``full`` cut down to the states of ``path`` in that order, then ``done``: each state's
    transitions that go on (not to ``fail``) go to the next state of the path instead."""
    states = {"done": full.states["done"], "fail": full.states["fail"]}
    for name, after in zip(path, [*path[1:], "done"], strict=True):
        state = full.states[name]
        states[name] = state.model_copy(
            update={
                "next": tuple(
                    t if t.to == "fail" else t.model_copy(update={"to": after}) for t in state.next
                )
            }
        )
    return full.model_copy(update={"states": states})


def _trial(hand, seed: int, path: list[str], watch=None):  # type: ignore[no-untyped-def]
    """A real trial of the scissors task through ``path``; the scene's watch; and the angle
    between the blades at each frame."""
    scenes, angles = [], []
    scissors = task("scissors")

    def build(spec, info, rng, ranges=None):  # type: ignore[no-untyped-def]
        scenes.append(scissors.build(spec, info, rng, ranges))
        return scenes[-1]

    def frame(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        angles.append(OPEN_ANGLE + float(data.joint("scissors_hinge").qpos[0]))
        if watch is not None:
            watch(model, data)

    machine = _through(shipped_machine("scissors"), path)
    result = run_trial(dataclasses.replace(scissors, build=build), hand, seed, machine=machine,
                       watch=frame)  # fmt: skip
    return result, scenes[0].monitor, np.array(angles)


CARRY = ["zero", "don", "spread", "grip", "lift", "feel", "open"]


def test_the_paper_hand_cuts_the_paper_through_and_the_threshold_ends_the_cut(scissors_hand):
    """A short real trial: put on, lifted, felt, carried to the paper, cut until the thumb's
    p_max passes the cut threshold. The paper is cut along the whole blade and the blades shut;
    only then does the thumb's reading rise past the threshold."""
    result, watch, angles = _trial(scissors_hand, 4,
                                   [*CARRY, "to_paper", "forward_paper", "cut_paper"])  # fmt: skip
    states = [s for _, s in result.transitions]
    assert states[-2:] == ["cut_paper", "done"], result.verdict.why  # by the threshold
    assert watch.cut.paper.engaged and watch.cut.paper.through
    assert angles[-1] < 0.02  # shut on the paper
    cut = shipped_machine("scissors").thresholds["cut"]
    assert result.ticks[-1].p_max.max() >= cut
    # Held on the hand throughout: the drawn pairs' play lets them move up to 4.3 mm on it
    # (seeds 0-23; the judge's limit is 8 mm).
    assert watch.slip < 0.005
    assert result.simulated_s < 20  # inside the machine's 30 s, at the board's 6.9 Hz frames


def test_the_acrylic_stops_the_blades_and_the_threshold_ends_the_cut(scissors_hand):
    """A short real trial straight to the acrylic: the blades close on its face and stay open
    there while the thumb presses, until its p_max passes the cut threshold."""
    result, watch, angles = _trial(scissors_hand, 7,
                           [*CARRY, "to_acrylic", "forward_acrylic", "cut_acrylic"])  # fmt: skip
    states = [s for _, s in result.transitions]
    assert states[-2:] == ["cut_acrylic", "done"], result.verdict.why
    acrylic = watch.cut.acrylic
    assert acrylic.engaged and acrylic.peak_force > 5  # the thumb's push, borne by the sheet
    assert acrylic.pressed < ACRYLIC_THICKNESS / 2  # not cut
    assert angles[-1] > 0.03  # the blades stayed open on it
    assert not watch.cut.paper.engaged
    assert result.simulated_s < 20  # inside the machine's 30 s, at the board's 6.9 Hz frames


def test_a_pair_dropped_in_the_lift_fails_where_it_is_dropped(scissors_hand):
    """The scissors pulled off the hand as it lifts them: the thumb, shutting them to feel its
    handle, feels nothing, and the trial fails in ``feel``, saying so."""

    def pull_off(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if data.time > 4.0 and data.body("scissors").xpos[2] > -0.2:
            address = int(model.joint(model.body("scissors").jntadr[0]).qposadr[0])
            data.qpos[address : address + 3] += [0.0, 0.3, -0.2]  # away and down, off the hand
            data.qvel[:] = 0.0

    result, _, _ = _trial(scissors_hand, 0, [*CARRY, "to_paper"], watch=pull_off)
    assert result.failed_state == "feel"
    assert "never felt its handle" in result.verdict.why or "did not feel" in result.verdict.why
