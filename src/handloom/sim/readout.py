"""Touch forces → one read-out frame in the board's layout, with a noise model of the knit.

The frame is what the authors' board sends: ``rows × columns`` channels (32 × 32), one value a
crossing of a row line and a column line, 10 bits (the board sends ``high × 32 + low``). A sensing
point reads at its (row channel, column channel); channel pairs that cross nowhere read only the
noise. The noise model has what the paper reports of the real sensors (Results, the processing
of touch readings): an offset per point (they zero each run on its first frames), drift, noise,
and a shift between the two layers that changes each point's sensitivity between sessions (they
retuned thresholds for it). ``NoiseModel(enabled=False)`` gives the exact reading.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

FULL_SCALE = 1023  # 10 bits
# Raw units per newton at a sensing point. No calibration of the knitted sensors is published;
# this gain puts the authors' egg thresholds (15 and 25 raw) at 1.5-2.5 N on a fingertip,
# the force of a careful grasp of an egg.
GAIN = 10.0
DRAW_AHEAD = 16  # frames of noise drawn at once


@dataclass(frozen=True)
class NoiseModel:
    enabled: bool = True
    offset: float = 20.0  # raw: each point's baseline, uniform in [0, offset)
    drift: float = 2.0  # raw per √s: a random walk of the baseline
    noise: float = 1.5  # raw: white noise of one read
    layer_shift: float = 0.25  # spread (log-normal σ) of each point's sensitivity
    seed: int = 0


@dataclass
class Readout:
    """The read-out board of one simulated hand: call :meth:`frame` once a read."""

    channels: tuple[tuple[int, int], ...]  # each touch site's (row, column) channel
    rows: int
    columns: int
    noise: NoiseModel = field(default_factory=NoiseModel)

    def __post_init__(self) -> None:
        rng = np.random.default_rng(self.noise.seed)
        self._rng = rng
        shape = (self.rows, self.columns)
        self._offset = rng.uniform(0, self.noise.offset, shape)
        self._gain = np.exp(rng.normal(0, self.noise.layer_shift, shape))
        self._drift = np.zeros(shape)
        self._last_time: float | None = None
        self._draws = np.zeros((0, 2, *shape))  # standard normals drawn ahead, a frame's a row
        # Each touch site's channel as an index into the flattened frame (sites may share one).
        self._flat = np.array([r * self.columns + c for r, c in self.channels], dtype=np.intp)

    def frame(self, forces: NDArray[np.float64], time: float) -> NDArray[np.uint16]:
        """The frame for the touch sites' normal forces (N, in ``channels`` order) at ``time``."""
        # Once a frame, in numpy throughout: it runs eleven times a simulated second.
        size = self.rows * self.columns
        weights = GAIN * np.asarray(forces, dtype=np.float64)
        pressed = np.bincount(self._flat, weights, minlength=size).reshape(self.rows, self.columns)
        if not self.noise.enabled:
            return np.clip(np.rint(pressed), 0, FULL_SCALE).astype(np.uint16)
        elapsed = 0.0 if self._last_time is None else max(0.0, time - self._last_time)
        self._last_time = time
        # The drift's step and the read's noise, drawn DRAW_AHEAD frames at a time: the same
        # numbers, in the same order, as two draws a frame, at a fraction of the cost.
        if not len(self._draws):
            self._draws = self._rng.standard_normal((DRAW_AHEAD, 2, self.rows, self.columns))
        draw, self._draws = self._draws[0], self._draws[1:]
        self._drift += self.noise.drift * np.sqrt(elapsed) * draw[0]
        value = self._offset + self._drift + self._gain * pressed
        value += self.noise.noise * draw[1]
        np.rint(value, out=value)
        np.clip(value, 0, FULL_SCALE, out=value)
        return value.astype(np.uint16)


def frame_bytes(frame: NDArray[np.uint16]) -> bytes:
    """A frame as the board sends it: row-major, two bytes a channel, ``high × 32 + low``."""
    values = frame.astype(np.int64).ravel()
    return bytes(np.column_stack([values // 32, values % 32]).astype(np.uint8).ravel())


def frame_from_bytes(data: bytes, rows: int = 32, columns: int = 32) -> NDArray[np.uint16]:
    pairs = np.frombuffer(data, dtype=np.uint8).reshape(-1, 2).astype(np.int64)
    return (pairs[:, 0] * 32 + pairs[:, 1]).reshape(rows, columns).astype(np.uint16)
