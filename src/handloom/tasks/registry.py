"""The tasks by name, as the paper's hands are named, and what each needs of a hand."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from handloom.errors import HandloomError
from handloom.sim.readout import (
    BITS_PER_BYTE,
    BOARD_BAUD,
    BYTES_PER_CHANNEL,
    NoiseModel,
    ResponseModel,
    transfer_time,
)
from handloom.tasks.egg import build as build_egg
from handloom.tasks.machine import Machine, machine_needs, shipped_machine
from handloom.tasks.scene import HandInfo, Ranges, Scene
from handloom.tasks.scissors import build as build_scissors
from handloom.tasks.water_bottle import build as build_water_bottle
from handloom.tasks.wing_screw import build as build_wing_screw

# The spec, the hand, the trial's random generator and the scene's ranges (None: shipped).
Builder = Callable[[mujoco.MjSpec, HandInfo, np.random.Generator, Ranges | None], Scene]


class UnknownTask(HandloomError):
    """No task has that name."""


@dataclass(frozen=True)
class Task:
    name: str
    summary: str
    hand: str  # the hand it was written for, in words; what its machine reads is its data's
    build: Builder

    def machine(self) -> Machine:
        return shipped_machine(self.name)

    @property
    def needs(self) -> str:
        """What a hand needs to do it: the hand in words, then what its machine file reads and
        moves (from the machine itself, so the two cannot disagree)."""
        return f"{self.hand}; its machine: {machine_needs(self.machine())}"

    def readout(self, rows: int = 32, columns: int = 32) -> dict[str, object]:
        """The read-out its trials run with (on the authors' 32 × 32 board unless told): the
        machine's frame rate, each frame's delay (its transfer over the link) and the models'
        numbers (docs/simulation.md gives their sources)."""
        noise = {k: v for k, v in asdict(NoiseModel()).items() if k not in ("enabled", "seed")}
        return {
            "frame_rate_hz": self.machine().frame_rate_hz,
            "frame_delay_s": round(transfer_time(rows, columns), 6),
            "board": {
                "rows": rows,
                "columns": columns,
                "baud": BOARD_BAUD,
                "bits_per_byte": BITS_PER_BYTE,
                "frame_bytes": rows * columns * BYTES_PER_CHANNEL,
            },
            "response": ResponseModel().parameters(),
            "noise": noise,
        }


def _tasks() -> dict[str, Task]:
    return {
        "egg": Task(
            "egg",
            "pick a hen's egg off a table, shake it, put it back, without breaking it",
            "sensorised fingers that close around a 45 × 60 mm egg (the paper's hand waited for "
            "three of its four fingers; this hand pinches with its two inner ones)",
            build_egg,
        ),
        "wing_screw": Task(
            "wing_screw",
            "tighten a wing screw, half a turn of the wrist at a time, until it is tight",
            "a sensorised finger off the wrist's axis, its sensing face leading as the wrist "
            "turns clockwise (the paper's: one rigid finger, offset 20 mm)",
            build_wing_screw,
        ),
        "water_bottle": Task(
            "water_bottle",
            "weigh a water bottle on two fingers; pour it if full, drop it in a bin if empty",
            "two lower fingers, sensorised, that cradle an 80 × 280 mm bottle lying across them, "
            "with a flexing and a spreading motor, as the paper's bottle hand has",
            build_water_bottle,
        ),
        "scissors": Task(
            "scissors",
            "put on office scissors, cut a sheet of paper, stop on a sheet of acrylic",
            "a thumb with a sensorised pad that flexes at a proximal joint, beside two fingers "
            "that point the same way, spread and flex at their distal joints (the paper's)",
            build_scissors,
        ),
    }


def tasks() -> dict[str, Task]:
    return _tasks()


def task(name: str) -> Task:
    known = _tasks()
    if name not in known:
        raise UnknownTask(f"no task {name!r}: the tasks are {', '.join(known)}")
    return known[name]
