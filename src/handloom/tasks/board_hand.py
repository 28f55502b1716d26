"""The simulated hand with the read-out board's clock: frames scanned at the board's rate while
the physics steps, each arriving one transfer time later, and the controller given the newest
frame that has fully arrived, as it is on the bench (it blocks on the serial link).

Times are counted in physics steps, so a frame's scan, its arrival and the tick that reads it
fall on steps exactly: frame k is scanned at the step nearest k / rate and arrives
``delay_steps`` later; tick k runs at that arrival.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.hand import SimHand
from handloom.sim.readout import Board, transfer_time
from handloom.tasks.sim_hand import TaskSimHand


def frame_delay(sim: SimHand) -> float:
    """Seconds a frame of this hand's board takes to arrive: its transfer over the link."""
    return transfer_time(sim.readout.rows, sim.readout.columns)


class BoardHand(TaskSimHand):
    """:class:`TaskSimHand` whose frames come from a :class:`~handloom.sim.readout.Board`."""

    def __init__(self, sim: SimHand, rate_hz: float,
                 monitor: Callable[[mujoco.MjData], None] | None = None) -> None:  # fmt: skip
        self.board = Board(sim.readout, rate_hz, frame_delay(sim))
        self._step = float(sim.model.opt.timestep)
        self._steps_per_frame = 1.0 / (rate_hz * self._step)
        self.delay_steps = max(0, round(self.board.delay_s / self._step))
        self._frames = 0  # frames scanned
        self._next_scan = 0  # the step the next frame is scanned at
        scene_monitor = monitor

        def watch(data: mujoco.MjData) -> None:
            if scene_monitor is not None:
                scene_monitor(data)
            if round(data.time / self._step) >= self._next_scan:
                self._scan()

        super().__init__(sim, watch)
        self._scan()  # the first frame: the hand as it starts

    def _scan(self) -> None:
        self.board.scan(self.sim.touch_forces(), self.sim.time)
        self._frames += 1
        self._next_scan = round(self._frames * self._steps_per_frame)

    def tick_step(self, k: int) -> int:
        """The step at which tick ``k`` runs: when frame ``k`` has arrived."""
        return round(k * self._steps_per_frame) + self.delay_steps

    def advance_to_tick(self, k: int) -> None:
        """Step the physics to tick ``k`` (at least one step)."""
        now = round(self.sim.time / self._step)
        self.advance(max(1, self.tick_step(k) - now) * self._step)

    def tactile_frame(self) -> NDArray[np.uint16]:
        return self.board.newest(self.sim.time, tolerance=self._step / 2)
