"""The hand interface over the simulation: motor roles and the spread group's outward sign,
checked by turning each joint in MuJoCo and seeing where its finger goes."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from handloom.sim.hand import SimHand
from handloom.tasks.hand_model import hand_files
from handloom.tasks.sim_hand import TaskSimHand

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.mark.parametrize("name", ["egg", "water_bottle"])
def test_flex_curls_toward_the_sensors_and_spread_opens_outward(name, tmp_path):
    hand = TaskSimHand(SimHand.load(hand_files(EXAMPLES / f"{name}.json", tmp_path).xml))
    model = hand.sim.model
    data = mujoco.MjData(model)
    palm = model.body("palm").id
    sensors = [i for i in range(model.nsite) if model.site(i).name.startswith("touch")]
    for motor in hand.motors:
        joint = model.joint(motor)
        body = int(joint.bodyid[0])
        low, high = hand.motor_range(motor)
        turn = 0.1 if hand.motor_role(motor) == "flex" else 0.1 * hand.outward(motor)
        sign = 1.0
        if not low <= turn <= high:
            # Only a finger turned to sweep in the palm's plane (the egg's inner two, a spread
            # joint beyond a knuckle) may have no room outward: it is tried inward, and must
            # move inward; any other motor out of range is a fault.
            turned = model.body_parentid[body] != palm and hand.motor_role(motor) == "spread"
            assert turned, f"{name} {motor}: 0.1 rad outward is outside its range {low, high}"
            turn, sign = -turn, -1.0
            assert low <= turn <= high, f"{name} {motor}: no room either way in {low, high}"
        data.qpos[:] = 0
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        before = data.subtree_com[body].copy()
        data.qpos[joint.qposadr[0]] = turn
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        after = data.subtree_com[body] - data.xpos[palm]
        moved = after - (before - data.xpos[palm])
        if hand.motor_role(motor) == "flex":
            assert moved[2] > 0, f"{name} {motor}: flexing moves the finger toward the sensors (+z)"
        else:
            out = before[:2] - data.subtree_com[palm][:2]  # from the whole hand's centre
            cosine = moved[:2] @ out / np.linalg.norm(moved[:2]) / np.linalg.norm(out)
            if abs(cosine) < 0.2:  # a finger on the middle line: no outward, the sign is kept
                assert hand.outward(motor) == 1.0
            else:
                why = f"{name} {motor}: spread > 0 turns it away from the middle"
                assert sign * cosine > 0, why
    # the sensors on a finger that flexes face +z (sim/touch.py); a finger turned to sweep in
    # the palm's plane (the egg's inner two: a spread joint beyond a knuckle) faces that way
    assert sensors
    sweeps = any(hand.motor_role(m) == "spread"
                 and model.body_parentid[model.joint(m).bodyid[0]] != palm
                 for m in hand.motors)  # fmt: skip
    for i in sensors:
        facing = data.site_xmat[i].reshape(3, 3)[2, 2]
        assert facing > 0.5 or (sweeps and abs(facing) < 0.3), model.site(i).name
