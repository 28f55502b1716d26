"""Motions of a simulated hand: the motor angle a joint's angle asks of its cable, and a plan of
every motor closing its joint and opening it again (what the video and the assembly sheet show).

A motor's goal is open loop, as the authors drive theirs: the angle that winds in exactly what
the pulling cable's routed path loses between the rest pose and the joint's target, over the
spool's radius. Everything is read from the compiled model (MuJoCo's own kinematics of the
tendons), so it works on any exported ``hand.xml``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.hand import SimHand

INSIDE = 0.01  # rad: aim this far inside a range's end, so no motor pushes its joint on a stop


def pulling_cable(hand: SimHand, joint: str) -> int:
    """The index (in ``hand.tendons``) of the cable a positive angle of ``joint``'s motor winds
    in: the one whose path its spool's travel lengthens (the other turns round the far pulley)."""
    model = hand.model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    before = data.ten_length.copy()
    data.qpos[model.joint(f"motor-{joint}-spool").qposadr[0]] += 1e-6
    mujoco.mj_forward(model, data)
    jacobian = data.ten_length - before
    own = [i for i, name in enumerate(hand.tendons) if name.startswith(f"{joint}-")]
    return max(own, key=lambda i: float(jacobian[i]))


def motor_goal(hand: SimHand, joint: str, angle: float, rest: NDArray[np.float64]) -> float:
    """The motor angle (rad) that takes ``joint`` from the pose ``rest`` (qpos) to ``angle``,
    the other joints staying: what its pulling cable's path loses, over the spool's radius."""
    return motor_goals(hand, {joint: angle}, rest)[joint]


def motor_goals(
    hand: SimHand, angles: dict[str, float], rest: NDArray[np.float64]
) -> dict[str, float]:
    """Each motor's angle (rad) that takes the hand from ``rest`` (qpos) to the pose where the
    joints named have these ``angles`` (rad) together: what each pulling cable's path loses
    between the two poses (a cable crossing other joints' pins changes with them too)."""
    model = hand.model
    data = mujoco.MjData(model)
    data.qpos[:] = rest
    mujoco.mj_forward(model, data)
    before = data.ten_length.copy()
    for joint, angle in angles.items():
        data.qpos[model.joint(joint).qposadr[0]] = angle
    mujoco.mj_forward(model, data)
    out = {}
    for joint in angles:
        if joint not in hand.motors:
            continue
        pull = pulling_cable(hand, joint)
        radius = 1.0 / float(model.actuator_gear[model.actuator(f"motor-{joint}").id, 0])
        out[joint] = float(before[pull] - data.ten_length[pull]) / radius
    return out


def _subtree(model: mujoco.MjModel, body: int) -> list[int]:
    return [b for b in range(model.nbody) if _descends(model, b, body)]


def _descends(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body != root and body != 0:
        body = int(model.body_parentid[body])
    return body == root


def _centre_at(hand: SimHand, joint: str, angle: float, bodies: list[int]) -> np.ndarray:
    data = mujoco.MjData(hand.model)
    data.qpos[hand.model.joint(joint).qposadr[0]] = angle
    mujoco.mj_forward(hand.model, data)
    return np.asarray(data.xipos[bodies].mean(axis=0), dtype=np.float64)


def closing_end(hand: SimHand, joint: str) -> float:
    """The end of a joint's free range that closes it, aimed a little inside: the way its
    flexor pulls; for a knuckle (no flexor), the way that brings what it carries toward the
    hand's other fingers (or, with none, its larger side)."""
    model = hand.model
    low, high = (float(v) for v in model.joint(joint).range)
    if f"{joint}-flexor" in hand.tendons:
        flexor = hand.tendons.index(f"{joint}-flexor")
        shorter = _centre_lengths(hand, joint, flexor)
        end = high if shorter else low
    else:
        child = int(model.joint(joint).bodyid[0])
        carried = _subtree(model, child)
        moving = [b for b in range(model.nbody) if model.body_dofnum[b] and b not in carried
                  and model.body_jntnum[b] and model.jnt_type[model.body_jntadr[b]]
                  == mujoco.mjtJoint.mjJNT_HINGE]  # fmt: skip
        if moving:
            data = mujoco.MjData(model)
            mujoco.mj_forward(model, data)
            others = data.xipos[moving].mean(axis=0)
            gap = [float(np.linalg.norm(_centre_at(hand, joint, a, carried) - others))
                   for a in (low, high)]  # fmt: skip
            end = high if gap[1] < gap[0] else low
        else:
            end = high if abs(high) >= abs(low) else low
    return end - float(np.sign(end)) * INSIDE if end else end


def _centre_lengths(hand: SimHand, joint: str, tendon: int) -> bool:
    """Whether turning ``joint`` positive shortens ``tendon`` (at rest)."""
    data = mujoco.MjData(hand.model)
    mujoco.mj_forward(hand.model, data)
    before = float(data.ten_length[tendon])
    data.qpos[hand.model.joint(joint).qposadr[0]] += 1e-4
    mujoco.mj_forward(hand.model, data)
    return float(data.ten_length[tendon]) < before


@dataclass(frozen=True)
class Stage:
    """Hold these motor goals (rad, by joint) for ``seconds``."""

    goals: dict[str, float]
    seconds: float


def close_and_open(
    hand: SimHand, one_by_one: bool = False, move: float = 0.8, hold: float = 0.4
) -> list[Stage]:
    """Every motor closing its joint and opening it again, all together or one after another;
    each move given ``move`` seconds (a motor turns at most its no-load speed), each pose held
    ``hold`` seconds, starting and ending at rest."""
    rest = hand.data.qpos.copy()
    targets = {j: closing_end(hand, j) for j in hand.motors}
    single = {j: motor_goal(hand, j, targets[j], rest) for j in hand.motors}
    closed = single if one_by_one else motor_goals(hand, targets, rest)
    opened = dict.fromkeys(hand.motors, 0.0)
    stages = [Stage(opened, hold)]
    groups = [[j] for j in hand.motors] if one_by_one else [list(hand.motors)]
    for group in groups:
        stages.append(Stage(opened | {j: closed[j] for j in group}, move + hold))
        stages.append(Stage(opened, move + hold))
    return stages


def run(hand: SimHand, stages: list[Stage]) -> None:
    for stage in stages:
        hand.set_motor_goals(stage.goals)
        hand.step(stage.seconds)
