"""Joint angles ↔ motor angles through a hand's cable model, read from its MJCF alone.

A motor's angle θ moves its spool carriage r·θ along the cable (the actuator's gear is 1/r), and
every cable that crosses a pin pulls on it with its tension times its arm there. The motor
angles that hold a set of joint angles are those at which the cables' torques on every driven
joint balance: the static equilibrium of the model's own tendons (their lengths, moment arms,
stiffness and slack length, as MuJoCo computes them at that pose), solved by Newton's method.
So the map is as nonlinear as the routing (a bowstrung span's arm changes as the joint turns)
and it pays out the loops that cross a turning knuckle, which a constant gear cannot. Gravity
and contact are left out: the map is what a controller knows of its hand, not the scene.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError

Array = NDArray[np.float64]
ITERATIONS = 30
TOLERANCE = 1e-7  # N·m: the largest joint torque left unbalanced
SLACK_SHARE = 1e-3  # of a cable's stiffness, kept when it is slack (see CableMap._cables)
END_TOLERANCE = 1e-9  # rad: a joint goal this close to its range's end is at the end
STEP_LIMIT = 0.2  # rad (or rad of motor): the largest Newton step, so a slack cable cannot fling it


class CableMapError(HandloomError):
    """The cables cannot hold the joints where asked: the message names the joint."""


class CableMap:
    """The cable model of ``model``'s motors. Arrays are in the order of ``model``'s actuators
    (each motor named by the hinge it drives)."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.motors = [model.actuator(i).name.removeprefix("motor-") for i in range(model.nu)]
        self.gear = np.array([model.actuator_gear[i, 0] for i in range(model.nu)])
        sliders = [int(model.actuator_trnid[i, 0]) for i in range(model.nu)]
        self._slider_qpos = np.array([model.jnt_qposadr[j] for j in sliders], dtype=np.intp)
        self._slider_dof = np.array([model.jnt_dofadr[j] for j in sliders], dtype=np.intp)
        hinges = [model.joint(m).id for m in self.motors]
        self._hinge_qpos = np.array([model.jnt_qposadr[j] for j in hinges], dtype=np.intp)
        self._hinge_dof = np.array([model.jnt_dofadr[j] for j in hinges], dtype=np.intp)
        self.ranges = np.array([model.jnt_range[j] for j in hinges], dtype=np.float64).reshape(
            -1, 2
        )
        self._stiffness = np.asarray(model.tendon_stiffness, dtype=np.float64)
        self._slack = np.asarray(model.tendon_lengthspring[:, 1], dtype=np.float64)
        self._dense = np.zeros((model.ntendon, model.nv))  # MuJoCo keeps ten_J sparse
        self._none = np.zeros(0, dtype=np.intp)
        # Each motor's two cables: the one its positive turn winds in (its carriage's travel
        # lengthens that cable's path) and the one it pays out.
        self._cables(np.zeros(len(self.motors)), np.zeros(len(self.motors)), self._none)
        on_spool = self._dense[:, self._slider_dof].reshape(model.ntendon, model.nu)
        self._pull = np.array([int(np.argmax(on_spool[:, m])) for m in range(model.nu)])
        self._release = np.array([int(np.argmin(on_spool[:, m])) for m in range(model.nu)])

    def _cables(self, joints: Array, spools: Array, driving: NDArray[np.intp]
                ) -> tuple[Array, Array, Array, Array]:  # fmt: skip
        """At these joint angles and spool travels (m): each cable's tension, its stiffness,
        and its length's Jacobian in the joints' and the spools' coordinates (cables × motors).

        A slack cable keeps a stiffness of SLACK_SHARE of its own (its tension goes a little
        below zero): where a loop that is not length-conserving has lost its pretension, the
        balance then shares the slack between its two sides by their arms, so that the joint
        has as little play one way as the other, and the answer is unique. A ``driving`` cable
        (one a motor holds its joint at the end of its range with) is held just taut instead,
        its tension free to go below zero: the other side may be slack, the stop holds it.
        """
        model, data = self.model, self.data
        data.qpos[:] = model.qpos0
        data.qpos[self._hinge_qpos] = joints
        data.qpos[self._slider_qpos] = spools
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_tendon(model, data)
        stretch = data.ten_length - self._slack
        stiffness = np.where(stretch > 0, self._stiffness, SLACK_SHARE * self._stiffness)
        stiffness[driving] = self._stiffness[driving]
        jacobian = self._dense
        mujoco.mju_sparse2dense(jacobian, data.ten_J, model.ten_J_rownnz, model.ten_J_rowadr,
                                model.ten_J_colind)  # fmt: skip
        return (
            stiffness * stretch,
            stiffness,
            jacobian[:, self._hinge_dof],
            jacobian[:, self._slider_dof],
        )

    def _driving(self, joints: Array) -> NDArray[np.intp]:
        """The cables that hold joints at an end of their range against the stop: the one
        that turns each such joint toward that end."""
        low, high = self.ranges[:, 0], self.ranges[:, 1]
        at_high = joints >= high - END_TOLERANCE
        at_low = (joints <= low + END_TOLERANCE) & ~at_high
        return np.concatenate([self._pull[at_high], self._release[at_low]])

    def _unbalanced(self, joints: Array, spools: Array) -> tuple[Array, Array, Array]:
        """The cables' torque on each driven joint, and its derivatives by the spools' travel
        and by the joints' angles (Gauss-Newton: the arms' own change is left out)."""
        tension, taut, at_joints, at_spools = self._cables(joints, spools, self._driving(joints))
        torque = -at_joints.T @ tension
        by_spool = -at_joints.T @ (taut[:, None] * at_spools)
        by_joint = -at_joints.T @ (taut[:, None] * at_joints)
        return torque, by_spool, by_joint

    def motor_angles(self, joints: Array) -> Array:
        """The motor angles (rad) that hold the driven joints at ``joints`` (rad)."""
        return self.holding(joints)[0]

    def holding(self, joints: Array) -> tuple[Array, Array]:
        """The motor angles (rad) that hold the driven joints at ``joints`` (rad), and the
        torque (N·m at each horn) the cables then pull on each motor."""
        joints = np.asarray(joints, dtype=np.float64)
        spools = np.zeros(len(self.motors))
        if not self.motors:
            return spools, spools.copy()
        for _ in range(ITERATIONS):
            torque, by_spool, _ = self._unbalanced(joints, spools)
            if np.max(np.abs(torque), initial=0.0) < TOLERANCE:
                break
            step = np.linalg.lstsq(by_spool, -torque, rcond=None)[0]
            spools += np.clip(step * self.gear, -STEP_LIMIT, STEP_LIMIT) / self.gear
        else:
            worst = int(np.argmax(np.abs(torque)))
            raise CableMapError(
                f"joint {self.motors[worst]}: its cables cannot hold it at "
                f"{joints[worst]:.3f} rad ({torque[worst]:.3g} N·m left unbalanced)"
            )
        tension, _, _, at_spools = self._cables(joints, spools, self._driving(joints))
        return np.asarray(spools * self.gear, dtype=np.float64), (at_spools.T @ tension) / self.gear

    def reachable(self, motor: int, limit: float, steps: int = 12) -> tuple[float, float]:
        """The part of ``motor``'s joint's free range over which the cables hold it (every
        other joint at rest) with no motor pulling more than ``limit`` (N·m): where another
        loop crosses its pin so that turning it stretches that whole loop, the motors cannot
        take it to the end of its free range."""
        ends = []
        for end in self.ranges[motor]:
            inside, outside = 0.0, float(end)
            if self._fits(motor, outside, limit):
                ends.append(outside)
                continue
            for _ in range(steps):  # bisection: a twelfth power of two of the range is enough
                middle = (inside + outside) / 2
                inside, outside = (middle, outside) if self._fits(motor, middle, limit) else (
                    inside, middle)  # fmt: skip
            ends.append(inside)
        return ends[0], ends[1]

    def _fits(self, motor: int, angle: float, limit: float) -> bool:
        joints = np.zeros(len(self.motors))
        joints[motor] = angle
        try:
            return bool(np.max(np.abs(self.holding(joints)[1])) <= limit)
        except CableMapError:
            return False

    def joint_angles(self, motors: Array) -> Array:
        """The driven joints' angles (rad, within their ranges) at which the cables balance
        with the motors at ``motors`` (rad): where an unloaded hand's joints go."""
        spools = np.asarray(motors, dtype=np.float64) / self.gear
        joints = np.zeros(len(self.motors))
        if not self.motors:
            return joints
        low, high = self.ranges[:, 0], self.ranges[:, 1]
        for _ in range(ITERATIONS):
            torque, _, by_joint = self._unbalanced(joints, spools)
            free = ~(((joints <= low) & (torque < 0)) | ((joints >= high) & (torque > 0)))
            if np.max(np.abs(torque[free]), initial=0.0) < TOLERANCE:
                break
            step = np.zeros_like(joints)
            if free.any():
                sub = by_joint[np.ix_(free, free)]
                step[free] = np.linalg.lstsq(sub, -torque[free], rcond=None)[0]
            joints = np.clip(joints + np.clip(step, -STEP_LIMIT, STEP_LIMIT), low, high)
        return joints
