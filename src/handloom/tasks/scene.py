"""What a task scene is: the objects added to the hand's MuJoCo spec, the frame its waypoints
are in, a watch on every physics step, and a judge of the trial.

A task's builder makes one per trial: ``build(spec, hand, rng) -> Scene``. It adds its objects
to ``spec`` (the hand's ``mujoco.MjSpec``; the mount is placed by the runner) and draws this
trial's random values from ``rng``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from handloom.errors import HandloomError

Ranges = Mapping[str, tuple[float, float]]


class SceneRangeError(HandloomError):
    """A machine file's ``[scene]`` table names a range its task does not draw."""


def scene_ranges(task: str, given: Ranges | None = None) -> dict[str, tuple[float, float]]:
    """The task's randomised ranges: its shipped ``[scene]`` table (tasks/data/TASK.toml), with
    ``given`` (a machine file's own) over it; a name the task does not draw is refused."""
    from handloom.tasks.machine import shipped_machine

    shipped = dict(shipped_machine(task).scene)
    unknown = sorted(set(given or {}) - set(shipped))
    if unknown:
        raise SceneRangeError(f"task {task}: scene: {', '.join(unknown)} is not drawn by this "
                              f"task (its ranges: {', '.join(sorted(shipped))})")  # fmt: skip
    return {**shipped, **(given or {})}


def draw(rng: np.random.Generator, ranges: Ranges, name: str) -> float:
    """One uniform draw from the named range."""
    low, high = ranges[name]
    return float(rng.uniform(low, high))


@dataclass(frozen=True)
class HandInfo:
    """What a scene may know of the hand: its sensor map and its grasp point."""

    name: str
    sensor_map: dict[str, Any]

    @property
    def grasp_point(self) -> NDArray[np.float64]:
        """The centroid of the sensing points (m, the hand's frame): what waypoints place."""
        points = np.array([p["position"] for p in self.sensor_map["points"]], dtype=np.float64)
        centre: NDArray[np.float64] = points.mean(axis=0) / 1000.0
        return centre


@dataclass(frozen=True)
class Verdict:
    success: bool
    why: str
    # Each part of the job judged apart, where a trial does several (the water bottle: the full
    # and the empty bottle): a baseline that does one part by luck shows in them.
    parts: dict[str, bool] = field(default_factory=dict)


@dataclass
class TrialRecord:
    """A trial as the judge sees it: per frame, the time, the state and the object's pose."""

    times: NDArray[np.float64]
    states: list[str]
    object_pose: NDArray[np.float64]  # per frame: x, y, z, qw, qx, qy, qz (m)
    flange: NDArray[np.float64]  # per frame: the same for the hand's root, where it really was
    p_max: NDArray[np.float64]  # per frame and finger
    outcome: str | None  # the controller's end: "success", "failure" or None (out of time)
    why: str
    others: dict[str, NDArray[np.float64]] = field(default_factory=dict)  # also_logged poses


@dataclass
class Scene:
    origin: NDArray[np.float64]  # where the waypoints' frame is, in the world (m)
    turn: Rotation  # how it is turned
    object_body: str  # its pose is logged every frame
    judge: Callable[[TrialRecord], Verdict]
    monitor: Callable[[mujoco.MjData], None] | None = None
    values: dict[str, float] = field(default_factory=dict)  # this trial's random draws
    # The point of the hand (m, the hand's frame) that waypoints place; None: the grasp point.
    anchor: NDArray[np.float64] | None = None
    also_logged: tuple[str, ...] = ()  # more bodies whose poses the judge reads, every frame
