"""Cable and pin friction: each hinge's dry friction from the capstan loss of the cables that cross
it and its pin's, growing with their tension; measured in MuJoCo on the egg hand."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from handloom.sim.friction import friction_matrix
from handloom.sim.hand import SimHand
from handloom.sim.hardware import CABLE, PIN
from handloom.sim.readout import NoiseModel
from handloom.tasks.hand_model import hand_files
from handloom.tasks.sim_hand import TaskSimHand

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def egg_model(tmp_path_factory: pytest.TempPathFactory) -> mujoco.MjModel:
    xml = hand_files(EXAMPLES / "egg.json", tmp_path_factory.mktemp("friction-egg")).xml
    return mujoco.MjModel.from_xml_path(str(xml))


def test_a_cable_rubs_only_on_the_pins_it_crosses_and_within_the_capstan_bound(egg_model):
    hinges = [egg_model.joint(i).name for i in range(egg_model.njnt)
              if egg_model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE]  # fmt: skip
    matrix = friction_matrix(egg_model, hinges)
    assert matrix.shape == (egg_model.ntendon, len(hinges))
    for t in range(egg_model.ntendon):
        name = egg_model.tendon(t).name
        own = name.split("-")[0]
        # its own joint, and only joints on the way there (a knuckle before a finger joint)
        assert matrix[t, hinges.index(own)] > 0, name
        for j, hinge in enumerate(hinges):
            if matrix[t, j] > 0 and hinge != own:
                assert hinge.startswith("k"), (name, hinge)
    # at most a whole turn's worth (2π of wrap) of the largest arm, plus the pin's most
    bound = 0.015 * (1 - np.exp(-CABLE.friction * 2 * np.pi)) + 2 * PIN.friction * PIN.radius
    assert matrix.max() < bound


def test_friction_grows_with_the_cables_tension(egg_model):
    hand = TaskSimHand(SimHand(egg_model, NoiseModel(enabled=False)))
    k5 = hand.sim.joints.index("k5")
    at_rest = float(egg_model.dof_frictionloss[hand.sim._hinge_dofs[k5]])
    assert at_rest > 0
    # toward the palm, k5 stretches its fingers' whole loops: their tension, so its friction, rises
    hand.set_motor_goals({"k5": hand.motor_range("k5")[0]})
    hand.sim.step(1.0)
    loaded = float(egg_model.dof_frictionloss[hand.sim._hinge_dofs[k5]])
    tensions = hand.sim.cable_tensions()
    assert max(tensions[f"j17-{side}"] for side in ("flexor", "extensor")) > 4 * CABLE.pretension
    assert loaded > 3 * at_rest
