"""What the Simulate mode plays: a recording of frames, each the hand's pose, the read-out frame
and each finger's p_max, from a trial running now, free play, or a task's ``--log`` file.

A recording grows while its trial runs (the trial's thread appends, the player reads), so its
frames are behind a lock of their own, never the Studio's.
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.tasks.hand_model import HandFiles
from handloom.tasks.machine import Machine
from handloom.tasks.registry import task as task_named
from handloom.tasks.tactile import TactileProcessor, patches
from handloom.tasks.trial import trial_setup


class LogError(HandloomError):
    """A log file the Studio cannot play; the message says what is wrong and where."""


@dataclass(frozen=True)
class Frame:
    time: float  # s
    qpos: NDArray[np.float64]
    mocap: NDArray[np.float64]  # one row per mocap body: x, y, z, qw, qx, qy, qz
    pressure: NDArray[np.float64]  # rows × columns: raw units above the baseline, clipped at 0
    p_max: NDArray[np.float64]  # per finger
    state: str


@dataclass
class Recording:
    """Frames of one model, played on the hand; ``verdict`` once the run is over."""

    title: str
    model: mujoco.MjModel
    fingers: list[str]
    thresholds: dict[str, float]
    tactile: TactileProcessor
    state_names: list[str] = field(default_factory=list)  # the machine's, in its order
    # the states that take the baseline again on entering: the frames after are zeroed afresh,
    # as the controller zeroed them
    rezero_states: frozenset[str] = frozenset()
    frames: list[Frame] = field(default_factory=list)
    transitions: list[tuple[float, str]] = field(default_factory=list)
    verdict: str | None = None
    done: bool = False
    lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def threshold(self) -> float:
        """The level the colours reach red at: the machine's highest threshold."""
        return max(self.thresholds.values(), default=25.0)

    def add(self, time: float, qpos: NDArray[np.float64], mocap: NDArray[np.float64],
            raw: NDArray[np.generic], state: str, p_max: NDArray[np.float64] | None = None
            ) -> None:  # fmt: skip
        """Append a frame from its raw read-out (processed here, in order)."""
        pressure = self.tactile.pressure(raw)
        if p_max is None:
            p_max = np.array([pressure[p.rows, p.columns].max() for p in self.tactile.patches])
        frame = Frame(time, np.array(qpos, dtype=np.float64), np.array(mocap, dtype=np.float64),
                      pressure, np.asarray(p_max, dtype=np.float64), state)  # fmt: skip
        with self.lock:
            entered = bool(self.transitions) and self.transitions[-1][1] != state
            if not self.transitions or entered:
                self.transitions.append((time, state))
            self.frames.append(frame)
        if entered and state in self.rezero_states:  # from the next frame, as the controller
            self.tactile.rezero()

    def count(self) -> int:
        with self.lock:
            return len(self.frames)

    def frame(self, k: int) -> Frame:
        with self.lock:
            return self.frames[k]

    def series(self, upto: int) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                         NDArray[np.float64]]:  # fmt: skip
        """Times, p_max (frames × fingers) and the state's number (in :attr:`state_names`) of
        the first ``upto`` frames."""
        with self.lock:
            shown = self.frames[:upto]
        if not shown:
            return np.zeros(0), np.zeros((0, len(self.fingers))), np.zeros(0)
        names = self.state_names
        number = [float(names.index(f.state)) if f.state in names else np.nan for f in shown]
        return (np.array([f.time for f in shown]), np.stack([f.p_max for f in shown]),
                np.array(number))  # fmt: skip


def rezeroing(machine: Machine) -> frozenset[str]:
    """The states of ``machine`` that take the tactile baseline again on entering."""
    return frozenset(name for name, state in machine.states.items() if state.rezero)


def mocap_rows(model: mujoco.MjModel, data: mujoco.MjData) -> NDArray[np.float64]:
    return np.concatenate([data.mocap_pos, data.mocap_quat], axis=1)[: model.nmocap].copy()


def log_trials(path: Path) -> list[str]:
    """The trials (``seed_S`` groups) of a ``task run --log`` file."""
    import h5py

    try:
        with h5py.File(path, "r") as f:
            names = [n for n in f if n.startswith("seed_") and isinstance(f[n], h5py.Group)]
    except OSError as error:
        raise LogError(f"{path}: not an HDF5 log of `handloom task run --log` ({error})") from None
    if not names:
        raise LogError(f"{path}: holds no trial (no seed_S group)")
    return sorted(names, key=lambda n: int(n.removeprefix("seed_")) if n[5:].isdigit() else 0)


def _dataset(group: Any, name: str, where: str) -> NDArray[Any]:
    if name not in group:
        raise LogError(f"{where}: has no {name!r} dataset, which playing it on the hand needs")
    return np.asarray(group[name][()])


def load_log(path: Path, trial: str, hand: HandFiles, machine: Machine | None = None
             ) -> Recording:  # fmt: skip
    """A log's trial as a recording on ``hand`` (the design the Studio holds): the task's
    scene for the trial's seed is built again, and every frame posed from its ``qpos``."""
    import h5py

    where = f"{path}: {trial}"
    with h5py.File(path, "r") as f:
        if trial not in f:
            raise LogError(f"{path}: has no trial {trial}; it has {', '.join(log_trials(path))}")
        group = f[trial]
        attrs = dict(group.attrs)
        if "ts" not in group:
            raise LogError(f"{where}: the trial never ran ({attrs.get('why', 'no frames')})")
        ts, raw = _dataset(group, "ts", where), _dataset(group, "pressure", where)
        qpos, p_max = _dataset(group, "qpos", where), _dataset(group, "p_max", where)
        state = _dataset(group, "state", where)
        mounts = np.asarray(group["mount_pose" if "mount_pose" in group else "flange_pose"][()])
        names = [str(n) for n in attrs.get("state_names", [])]
        fingers = [str(n) for n in group["p_max"].attrs.get("fingers", [])]
    task = task_named(str(attrs["task"]))
    setup = trial_setup(task, hand, int(attrs["seed"]), machine or task.machine())
    model = setup.model
    if qpos.shape[1] != model.nq:
        raise LogError(
            f"{where}: recorded on a hand of {qpos.shape[1]} joint positions ({attrs['hand']}); "
            f"this design's has {model.nq}: open the design the log was recorded on"
        )
    tactile = TactileProcessor(
        patches(hand.sensor_map), (machine or task.machine()).baseline_frames
    )
    thresholds = {k: float(v) for k, v in json.loads(str(attrs.get("thresholds", "{}"))).items()}
    made = Recording(f"{path.name} {trial}", model, fingers or tactile.fingers, thresholds, tactile,
                     names or list((machine or task.machine()).states),
                     rezero_states=rezeroing(machine or task.machine()))  # fmt: skip
    data = mujoco.MjData(model)
    mount = int(model.body("mount").mocapid[0])
    for k in range(len(ts)):
        data.mocap_pos[mount], data.mocap_quat[mount] = mounts[k, :3], mounts[k, 3:]
        made.add(float(ts[k]), qpos[k], mocap_rows(model, data), raw[k],
                 names[int(state[k])] if names else "", p_max[k])  # fmt: skip
    outcome = "success" if bool(attrs.get("success")) else "FAIL"
    made.verdict = f"{outcome} seed {attrs['seed']}: {attrs.get('why', '')}".strip()
    made.done = True
    return made
