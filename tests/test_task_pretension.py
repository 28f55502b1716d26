"""Each trial's cables are tensioned to the pretension it draws (the paper's "approx. 20-30 N"):
at rest every cable of the hand carries the drawn tension's difference from the model's nominal
25 N more than it does in the hand's own model, and nothing else in the scene changes."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from handloom.sim.hardware import CABLE
from handloom.tasks.hand_model import hand_files
from handloom.tasks.pretension import PRETENSION
from handloom.tasks.registry import task
from handloom.tasks.scene import scene_ranges
from handloom.tasks.trial import trial_setup

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def egg_hand(tmp_path_factory):
    return hand_files(EXAMPLES / "egg.json", tmp_path_factory.mktemp("egg-hand"))


def _rest_tensions(model: mujoco.MjModel) -> dict[str, float]:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return {
        model.tendon(i).name: float(model.tendon_stiffness[i]
                                    * (data.ten_length[i] - model.tendon_lengthspring[i, 1]))
        for i in range(model.ntendon) if model.tendon_stiffness[i] > 0
    }  # fmt: skip


@pytest.mark.parametrize("seed", [3, 4])
def test_every_cable_carries_the_drawn_pretension_at_rest(egg_hand, seed):
    own = _rest_tensions(mujoco.MjModel.from_xml_path(str(egg_hand.xml)))
    setup = trial_setup(task("egg"), egg_hand, seed, task("egg").machine())
    drawn = setup.scene.values[PRETENSION]
    low, high = scene_ranges("egg")[PRETENSION]
    assert (low, high) == (20.0, 30.0) and low <= drawn <= high
    tensioned = _rest_tensions(setup.model)
    assert own and set(own) <= set(tensioned)
    for name, tension in own.items():
        assert tensioned[name] - tension == pytest.approx(drawn - CABLE.pretension, abs=1e-3), name


def test_the_scene_draws_the_same_with_the_pretension_drawn_after_it(egg_hand):
    """The pretension is drawn after the scene's own values, so a seed's egg is where it was."""
    setup = trial_setup(task("egg"), egg_hand, 5, task("egg").machine())
    rng = np.random.default_rng(5)
    spec = mujoco.MjSpec.from_file(str(egg_hand.xml))
    alone = task("egg").build(spec, egg_hand.info, rng, scene_ranges("egg"))
    assert {k: v for k, v in setup.scene.values.items() if k != PRETENSION} == alone.values
