"""The hand hung from the arm by a stiff weld, for scenes where what the hand holds must ride
with it (the bottle, the scissors).

MuJoCo gives a mocap body no velocity, so a surface fixed to one does not carry what touches it:
a bottle resting on the fingers stayed put while the hand slid away under it, and a pair of
scissors on the fingers was shoved along by its contacts sinking in step after step (tens of
newtons on the fingers and the thumb's pad while the arm moved at 0.1 m/s, none while it stood).
:func:`hang_on_weld` makes the hand's root (the spec's ``mount``, renamed ``flange``) a free body
welded to a new mocap ``mount`` that the runner moves, so the hand moves with a velocity and
carries what it holds. The weld's 2 ms time constant holds it within a fraction of a millimetre.
"""

from __future__ import annotations

import mujoco


def hang_on_weld(spec: mujoco.MjSpec) -> None:
    """Hang the hand from the arm by a stiff weld instead of fixing it to the moved body."""
    flange = spec.body("mount")
    flange.name = "flange"
    flange.mocap = False
    flange.add_freejoint(name="flange")
    spec.worldbody.add_body(name="mount", mocap=True)
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name="arm", name1="flange", name2="mount",
                      objtype=mujoco.mjtObj.mjOBJ_BODY, solref=[0.002, 1.0],
                      data=[0.0] * 6 + [1.0, 0.0, 0.0, 0.0, 1.0, 0.0])  # fmt: skip


def start_on_arm(data: mujoco.MjData) -> None:
    """Put the free flange where the runner put the arm, at rest (call once, at the first
    step)."""
    model = data.model
    address = model.jnt_qposadr[model.joint("flange").id]
    mocap = model.body("mount").mocapid[0]
    data.qpos[address : address + 3] = data.mocap_pos[mocap]
    data.qpos[address + 3 : address + 7] = data.mocap_quat[mocap]
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
