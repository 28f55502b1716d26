"""Cable and pin friction as each hinge's dry friction, growing with the cables' tension.

A cable sliding round a total turn θ loses tension by the capstan law, T_out = T_in·e^(-μθ), so
between the spool and a pin it crosses the cable's tension differs by T·(1 - e^(-μθ)), and the
joint feels that difference times the cable's arm there as friction. The pin, a steel dowel in
its printed hole, adds μ_pin·r_pin times the cable's pull on it (2·T·sin(φ/2) for a cable turned
by φ there). Both are linear in each cable's tension, so a hand's friction is one matrix
(cables × hinges) applied to the present tensions every few steps and written to MuJoCo's
``dof_frictionloss``: a constant frictionloss (MuJoCo's own) could not grow as a grip tightens,
and a tendon's frictionloss acts on the cable's stretch, not on its sliding.

θ is measured from the model at rest along each cable's path (its sites, which follow the
routed channel point by point and round each pin), from where it leaves the motor box to the
pin; the spool and its return pulley are the motor's, not the hand's, and are left out.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.hardware import CABLE, PIN

Array = NDArray[np.float64]
WRAP_AT = "-at-"  # wrap cylinders are named CABLE-at-JOINT (sim/cables.py)


def _turns(points: Array) -> Array:
    """The angle (rad) a polyline turns at each of its inner points."""
    d = np.diff(points, axis=0)
    lengths = np.linalg.norm(d, axis=1)
    d = d[lengths > 1e-9] / lengths[lengths > 1e-9, None]
    cosines = np.clip((d[:-1] * d[1:]).sum(axis=1), -1.0, 1.0)
    return np.asarray(np.arccos(cosines), dtype=np.float64)


def friction_matrix(model: mujoco.MjModel, hinges: list[str]) -> Array:
    """Cables × ``hinges``: each hinge's dry friction (N·m) per newton of each cable's tension."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    jacobian = np.zeros((model.ntendon, model.nv))
    mujoco.mju_sparse2dense(jacobian, data.ten_J, model.ten_J_rownnz, model.ten_J_rowadr,
                            model.ten_J_colind)  # fmt: skip
    column = {h: k for k, h in enumerate(hinges)}
    out = np.zeros((model.ntendon, len(hinges)))
    site = mujoco.mjtWrap.mjWRAP_SITE
    for t in range(model.ntendon):
        start, count = int(model.tendon_adr[t]), int(model.tendon_num[t])
        points: list[Array] = []
        at_pin: list[tuple[str, int]] = []  # (hinge, index of the site before its wrap)
        for k in range(start, start + count):
            obj = int(model.wrap_objid[k])
            if model.wrap_type[k] == site:
                body = model.body(int(model.site_bodyid[obj])).name
                if body == "mount" or body.startswith("spool-"):
                    continue  # the spool and its return pulley: the motor's own
                points.append(np.array(data.site_xpos[obj]))
            else:
                name = model.geom(obj).name
                if WRAP_AT in name:
                    at_pin.append((name.rsplit(WRAP_AT, 1)[1], len(points) - 1))
        if len(points) < 3:
            continue
        turns = np.concatenate([[0.0], _turns(np.array(points)), [0.0]])
        before = np.cumsum(turns)
        for hinge, k in at_pin:
            if hinge not in column or k < 0:
                continue
            j = column[hinge]
            arm = abs(float(jacobian[t, int(model.jnt_dofadr[model.joint(hinge).id])]))
            wrap = float(before[min(k + 1, len(turns) - 1)])  # through the pin's own turn
            turned = float(turns[k] + turns[min(k + 1, len(turns) - 1)])
            out[t, j] += arm * (1 - np.exp(-CABLE.friction * wrap))
            out[t, j] += PIN.friction * PIN.radius * 2 * np.sin(min(turned, np.pi) / 2)
    return out
