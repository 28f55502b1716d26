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
    """The motor angle (rad) that takes ``joint`` from the pose ``rest`` (qpos) to ``angle``:
    what its pulling cable's path loses, over the spool's radius."""
    model = hand.model
    data = mujoco.MjData(model)
    data.qpos[:] = rest
    mujoco.mj_forward(model, data)
    pull = pulling_cable(hand, joint)
    before = float(data.ten_length[pull])
    data.qpos[model.joint(joint).qposadr[0]] = angle
    mujoco.mj_forward(model, data)
    radius = 1.0 / float(model.actuator_gear[model.actuator(f"motor-{joint}").id, 0])
    return (before - float(data.ten_length[pull])) / radius


def closing_end(hand: SimHand, joint: str) -> float:
    """The end of a joint's free range that closes it: the one farther from the rest angle
    (a finger's flexion; a knuckle's larger side), aimed a little inside."""
    low, high = (float(v) for v in hand.model.joint(joint).range)
    end = high if abs(high) >= abs(low) else low
    return end - float(np.sign(end)) * INSIDE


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
    closed = {j: motor_goal(hand, j, closing_end(hand, j), rest) for j in hand.motors}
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
