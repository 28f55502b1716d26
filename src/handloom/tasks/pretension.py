"""Each trial's cable pretension, drawn from the task's ``[scene]`` range: the paper tensions its
cables to "approx. 20-30 N" by hand (Fabrication, Hand Structure), so a built hand's loops sit
anywhere in that range, and a machine tuned on the model's nominal 25 N must work across it.

The hand's MJCF sets every cable's slack length so that it carries the nominal pretension at
rest (``sim/mjcf.py``); a trial's pretension moves each cable's slack length by the difference
over its stiffness, so the same cable carries the drawn tension at rest instead.
"""

from __future__ import annotations

import mujoco
import numpy as np

from handloom.sim.hardware import CABLE
from handloom.tasks.scene import Ranges, draw

PRETENSION = "cable_pretension_n"  # the [scene] range's name


def draw_pretension(rng: np.random.Generator, ranges: Ranges) -> float | None:
    """The trial's pretension (N), if the task's ranges draw one."""
    return draw(rng, ranges, PRETENSION) if PRETENSION in ranges else None


def set_pretension(spec: mujoco.MjSpec, cables: list[str], tension: float) -> None:
    """Tension the named cables of ``spec`` to ``tension`` N at rest, from the nominal
    :data:`~handloom.sim.hardware.CABLE` pretension each was made with."""
    for name in cables:
        tendon = spec.tendon(name)
        stiffness = float(tendon.stiffness[0])
        if stiffness <= 0:
            continue
        low, slack = (float(v) for v in tendon.springlength)
        tendon.springlength = [low, slack + (CABLE.pretension - tension) / stiffness]
