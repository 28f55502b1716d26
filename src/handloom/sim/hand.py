"""Step a simulated hand: motor goals in; joint angles, cable tensions and read-out frames out;
the wrist mount moved like the arm moves the real one.

Everything is read from the MJCF alone (names and its ``readout`` numeric), so a hand written by
``handloom sim export`` loads here without the design. A motor's goal moves no faster than its
no-load speed (the servo's profile); its torque is limited in the MJCF to the goal current's and
falls with speed along the motor's speed-torque line (the spool's damping); each hinge's dry
friction follows its cables' present tension (:mod:`~handloom.sim.friction`), updated every 2 ms.
"""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.friction import friction_matrix
from handloom.sim.hardware import MOTOR
from handloom.sim.readout import NoiseModel, Readout

# Steps between updates of the hinges' friction from the cables' tension: 2 ms at TIMESTEP, far
# inside the time a grip's tension takes to change (tens of ms); every step would add a third
# to a bare hand's step time in Python's overhead alone.
FRICTION_EVERY = 4
TOUCH_NAME = re.compile(r"touch-r(\d+)-c(\d+)(-on-.+)?$")  # -on-BODY: a second site, same point


class SimHand:
    def __init__(self, model: mujoco.MjModel, noise: NoiseModel | None = None) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        hinge = mujoco.mjtJoint.mjJNT_HINGE
        self.joints = [model.joint(i).name for i in range(model.njnt) if model.jnt_type[i] == hinge]
        self.motors = [model.actuator(i).name.removeprefix("motor-") for i in range(model.nu)]
        self.tendons = [model.tendon(i).name for i in range(model.ntendon)]
        self._goal = np.zeros(model.nu)
        self._touch_sensors = []
        channels = []
        for i in range(model.nsensor):
            match = TOUCH_NAME.match(model.sensor(i).name)
            if match and model.sensor_type[i] == mujoco.mjtSensor.mjSENS_TOUCH:
                self._touch_sensors.append(int(model.sensor_adr[i]))
                channels.append((int(match.group(1)), int(match.group(2))))
        self._touch_index = np.array(self._touch_sensors, dtype=np.intp)
        rows, columns = (int(v) for v in model.numeric("readout").data)
        self.readout = Readout(tuple(channels), rows, columns, noise or NoiseModel())
        self._mount = model.body("mount").mocapid[0]
        self._hinge_dofs = np.array([model.joint(n).dofadr[0] for n in self.joints], dtype=np.intp)
        self._friction = friction_matrix(model, self.joints)
        self._slack = np.array(model.tendon_lengthspring[:, 1])
        self._stiffness = np.array(model.tendon_stiffness)
        # Views and buffers kept for the update every FRICTION_EVERY steps (Python's overhead
        # there is most of its cost), and the hinges' dofs as a slice where they run in order.
        self._lengths = self.data.ten_length
        self._tension = np.zeros(model.ntendon)
        self._hinge_friction = np.zeros(len(self.joints))
        dofs = self._hinge_dofs
        contiguous = len(dofs) > 0 and bool(np.all(np.diff(dofs) == 1))
        self._hinge_slice = slice(int(dofs[0]), int(dofs[-1]) + 1) if contiguous else None
        self._since_friction = 0
        mujoco.mj_forward(model, self.data)
        self._update_friction()

    @classmethod
    def load(cls, path: Path, noise: NoiseModel | None = None) -> SimHand:
        return cls(mujoco.MjModel.from_xml_path(str(path)), noise)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        """Goal angles (rad) of the motors named by their joints; a motor starts at 0."""
        for joint, angle in goals.items():
            if joint not in self.motors:
                raise KeyError(f"no motor drives {joint!r}: the motors are {self.motors}")
            self._goal[self.motors.index(joint)] = angle

    def step(self, seconds: float | None = None) -> None:
        """Advance by ``seconds`` (one time step if None)."""
        dt = self.model.opt.timestep
        most = MOTOR.no_load_speed * dt
        for _ in range(1 if seconds is None else max(1, round(seconds / dt))):
            ctrl = self.data.ctrl
            ctrl[:] = ctrl + np.clip(self._goal - ctrl, -most, most)
            mujoco.mj_step(self.model, self.data)
            self._since_friction += 1
            if self._since_friction >= FRICTION_EVERY:
                self._update_friction()

    def _update_friction(self) -> None:
        """Each hinge's dry friction from its cables' tension now (for the next steps)."""
        self._since_friction = 0
        if not len(self._hinge_dofs) or not len(self._stiffness):
            return
        tension = self._tension
        np.subtract(self._lengths, self._slack, out=tension)
        np.maximum(tension, 0.0, out=tension)
        tension *= self._stiffness
        np.dot(tension, self._friction, out=self._hinge_friction)
        if self._hinge_slice is not None:
            self.model.dof_frictionloss[self._hinge_slice] = self._hinge_friction
        else:
            self.model.dof_frictionloss[self._hinge_dofs] = self._hinge_friction

    def joint_angles(self) -> dict[str, float]:
        return {n: float(self.data.joint(n).qpos[0]) for n in self.joints}

    def motor_angles(self) -> dict[str, float]:
        """Each motor's angle (rad), from its spool's travel along the cable."""
        gear = self.model.actuator_gear[:, 0]
        return {
            n: float(self.data.actuator_length[i])
            for i, n in enumerate(self.motors)
            if gear[i] != 0
        }

    def motor_currents(self) -> dict[str, float]:
        """Each motor's current (A), as a Dynamixel's Present Current reports it: its torque
        over the torque constant, plus the standby draw."""
        torque = np.abs(self.data.actuator_force)
        current = torque / MOTOR.torque_constant + MOTOR.standby_current
        return dict(zip(self.motors, current.tolist(), strict=True))

    def cable_tensions(self) -> dict[str, float]:
        """Each cable's tension (N): its stretch past its slack length times its stiffness."""
        slack = self.model.tendon_lengthspring[:, 1]
        stretch = np.maximum(0.0, self.data.ten_length - slack)
        return dict(
            zip(self.tendons, (self.model.tendon_stiffness * stretch).tolist(), strict=True)
        )

    def touch_forces(self) -> NDArray[np.float64]:
        return np.asarray(self.data.sensordata[self._touch_index], dtype=np.float64)

    def tactile_frame(self) -> NDArray[np.uint16]:
        """One read-out frame (rows × columns), as the board sends it."""
        return self.readout.frame(self.touch_forces(), self.time)

    def move_mount(
        self, position: NDArray[np.float64], quaternion: NDArray[np.float64] | None = None
    ) -> None:
        """Put the wrist mount (the arm's flange) at ``position`` (m), turned by ``quaternion``
        (w, x, y, z); the hand follows from the next step."""
        self.data.mocap_pos[self._mount] = position
        if quaternion is not None:
            self.data.mocap_quat[self._mount] = quaternion
