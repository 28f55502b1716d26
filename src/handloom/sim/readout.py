"""Touch forces → one read-out frame in the board's layout, as slow and soft as the knit.

The frame is what the authors' board sends: ``rows × columns`` channels (32 × 32), one value a
crossing of a row line and a column line, 10 bits (the board sends ``high × 32 + low``). A sensing
point reads at its (row channel, column channel); channel pairs that cross nowhere read only the
noise. ``docs/simulation.md`` ("The read-out and its noise") gives every number below with its
source, or says that it is an assumption.

The knit's response (:class:`ResponseModel`): each sensing point is a piezoresistive junction
whose conductance grows with the force on it (its resistance falls as a power of the force), read
through the board's divider, so the reading rises steeply and then flattens toward the divider's
top. The junction recovers more slowly than it is pressed (hysteresis: unloading reads above
loading) and creeps up under a held load. The matrix is passive and read without isolation, so a
channel also conducts through sneak paths of three pressed junctions: pressing (r1, c1), (r1,
c2) and (r2, c1) makes (r2, c2) read (a ghost).

The noise (:class:`NoiseModel`), all of it assumed (the paper names the effects, not their
sizes; Results, the processing of touch readings): an offset per point (the authors zero each
run on its first frames), drift, white noise, and a shift between the two layers that changes
each point's sensitivity between sessions (they retuned thresholds for it).

The board's clock (:class:`Board`): it scans the matrix once a frame period and sends the frame
over its serial link, so a frame arrives one transfer time after it was scanned, and whoever
asks for a frame gets the newest one that has fully arrived.
"""

from __future__ import annotations

from collections import deque
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError

FULL_SCALE = 1023  # 10 bits
# Raw units per newton at a sensing point, for small forces. No calibration of the knitted
# sensors is published; this gain puts the authors' egg thresholds (15 and 25 raw) at 1.5-2.5 N
# on a fingertip, the force of a careful grasp of an egg.
GAIN = 10.0
DRAW_AHEAD = 16  # frames of noise drawn at once

BOARD_BAUD = 230_400  # the authors' read-out board's serial link
BITS_PER_BYTE = 10  # 8N1 framing: a start bit, eight data bits, a stop bit
BYTES_PER_CHANNEL = 2  # high × 32 + low
# The authors' logged frame rate (issue 24, from their logs); the link's ceiling is 1/transfer.
LOGGED_FRAME_RATE_HZ = 6.9


class ReadoutError(HandloomError):
    """A read-out set up so that no board could run it, or asked for a frame it has not sent."""


def transfer_time(rows: int = 32, columns: int = 32, baud: int = BOARD_BAUD) -> float:
    """Seconds the board takes to send one frame of ``rows × columns`` channels over its link."""
    return rows * columns * BYTES_PER_CHANNEL * BITS_PER_BYTE / baud


@dataclass(frozen=True)
class NoiseModel:
    enabled: bool = True
    offset: float = 20.0  # raw: each point's baseline, uniform in [0, offset)
    drift: float = 2.0  # raw per √s: a random walk of the baseline
    noise: float = 1.5  # raw: white noise of one read
    layer_shift: float = 0.25  # spread (log-normal σ) of each point's sensitivity
    seed: int = 0


@dataclass(frozen=True)
class ResponseModel:
    """The knit's response. ``enabled=False`` reads :data:`GAIN` raw units per newton, linear,
    instant and without ghosts (the reading of an ideal sensor)."""

    enabled: bool = True
    full: float = 400.0  # raw: the divider's top, approached as the junction's resistance falls
    exponent: float = 1.0  # n: the junction's conductance grows as force^n (resistance as F^-n)
    recovery_s: float = 0.3  # s: the time constant of a junction's recovery as it is unloaded
    creep: float = 0.05  # the fraction a held load's reading rises by as the knit creeps
    creep_s: float = 5.0  # s: the creep's time constant
    ghosting: bool = True  # sneak paths through pressed junctions (a passive matrix)

    @property
    def half_force(self) -> float:
        """N: the force that reads half of ``full`` (the slope at zero is :data:`GAIN`)."""
        return self.full / GAIN

    def parameters(self) -> dict[str, float | bool]:
        return asdict(self) | {"half_force_n": self.half_force, "gain_per_n": GAIN}


def sneak(conductance: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each channel's conductance through sneak paths of three junctions in series (row i →
    column c' → row r' → column j): Σ over r' ≠ i, c' ≠ j of 1 / (1/G[i,c'] + 1/G[r',c'] +
    1/G[r',j]), the first order of a floating passive matrix. Only pressed junctions conduct, so
    it is computed on the rows and columns that hold one."""
    out = np.zeros_like(conductance)
    rows = np.flatnonzero(conductance.any(axis=1))
    columns = np.flatnonzero(conductance.any(axis=0))
    if len(rows) < 2 or len(columns) < 2:
        return out  # a sneak path needs two rows and two columns
    g = conductance[np.ix_(rows, columns)]
    with np.errstate(divide="ignore"):
        r = np.where(g > 0, 1.0 / np.where(g > 0, g, 1.0), np.inf)
    # total[i, j, r', c'] = r[i, c'] + r[r', c'] + r[r', j]
    total = r[:, None, None, :] + r[None, None, :, :] + r.T[None, :, :, None]
    n_rows, n_columns = g.shape
    total[np.arange(n_rows), :, np.arange(n_rows), :] = np.inf  # r' = i: no path
    total[:, np.arange(n_columns), :, np.arange(n_columns)] = np.inf  # c' = j: no path
    out[np.ix_(rows, columns)] = (1.0 / total).sum(axis=(2, 3))
    return out


@dataclass
class Readout:
    """The read-out board of one simulated hand: call :meth:`frame` once a read."""

    channels: tuple[tuple[int, int], ...]  # each touch site's (row, column) channel
    rows: int
    columns: int
    noise: NoiseModel = field(default_factory=NoiseModel)
    response: ResponseModel = field(default_factory=ResponseModel)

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
        self._held = np.zeros(shape)  # each junction's conductance, recovering as it unloads
        self._crept = np.zeros(shape)  # and what creep has added to it

    def _knit(self, force: NDArray[np.float64], elapsed: float) -> NDArray[np.float64]:
        """Raw units (before offset, drift and noise) for each channel's force (N)."""
        r = self.response
        if not r.enabled:
            sensed = force * self._gain if self.noise.enabled else force
            return GAIN * sensed
        # Conductance over the divider's reference, so the reading is full · g / (1 + g).
        g = (force / r.half_force) ** r.exponent
        if self.noise.enabled:
            g *= self._gain
        recovered = np.exp(-elapsed / r.recovery_s)
        held = np.maximum(g, g + (self._held - g) * recovered)  # pressed at once, eased off
        crept = self._crept + (r.creep * held - self._crept) * (1.0 - np.exp(-elapsed / r.creep_s))
        self._held, self._crept = held, crept
        total = held + crept
        if r.ghosting:
            total = total + sneak(total)
        raw: NDArray[np.float64] = r.full * total / (1.0 + total)
        return raw

    def frame(self, forces: NDArray[np.float64], time: float) -> NDArray[np.uint16]:
        """The frame for the touch sites' normal forces (N, in ``channels`` order) at ``time``."""
        # Once a frame, in numpy throughout: it runs several times a simulated second.
        size = self.rows * self.columns
        force = np.asarray(forces, dtype=np.float64)
        pressed = np.bincount(self._flat, force, minlength=size).astype(np.float64, copy=False)
        pressed = pressed.reshape(self.rows, self.columns)
        elapsed = 0.0 if self._last_time is None else max(0.0, time - self._last_time)
        self._last_time = time
        raw = self._knit(pressed, elapsed)
        if not self.noise.enabled:
            return np.clip(np.rint(raw), 0, FULL_SCALE).astype(np.uint16)
        # The drift's step and the read's noise, drawn DRAW_AHEAD frames at a time: the same
        # numbers, in the same order, as two draws a frame, at a fraction of the cost.
        if not len(self._draws):
            self._draws = self._rng.standard_normal((DRAW_AHEAD, 2, self.rows, self.columns))
        draw, self._draws = self._draws[0], self._draws[1:]
        self._drift += self.noise.drift * np.sqrt(elapsed) * draw[0]
        value = self._offset + self._drift + raw
        value += self.noise.noise * draw[1]
        np.rint(value, out=value)
        np.clip(value, 0, FULL_SCALE, out=value)
        return value.astype(np.uint16)


@dataclass
class Board:
    """The board's clock: :meth:`scan` makes a frame of the forces at that instant and sends it,
    to arrive ``delay_s`` later; :meth:`newest` is the newest frame fully arrived by then."""

    readout: Readout
    rate_hz: float
    delay_s: float
    _sent: deque[tuple[float, float, NDArray[np.uint16]]] = field(default_factory=deque)
    _newest: tuple[float, NDArray[np.uint16]] | None = None  # (scanned at, frame)

    def __post_init__(self) -> None:
        if self.rate_hz <= 0 or self.delay_s < 0:
            raise ReadoutError(
                f"read-out: a frame rate of {self.rate_hz} Hz and a delay of {self.delay_s} s "
                "cannot be: the rate must be above 0 and the delay at least 0"
            )
        if self.delay_s * self.rate_hz > 1.0 + 1e-9:
            raise ReadoutError(
                f"read-out: {self.rate_hz} frames a second cannot each take {self.delay_s:.4f} s "
                f"to send over one link: at most {1 / self.delay_s:.2f} frames a second"
            )

    @property
    def period(self) -> float:
        return 1.0 / self.rate_hz

    def scan(self, forces: NDArray[np.float64], time: float) -> None:
        self._sent.append((time + self.delay_s, time, self.readout.frame(forces, time)))

    def newest(self, time: float, tolerance: float = 1e-9) -> NDArray[np.uint16]:
        while self._sent and self._sent[0][0] <= time + tolerance:
            _, scanned, frame = self._sent.popleft()
            self._newest = (scanned, frame)
        if self._newest is None:
            raise ReadoutError(f"read-out: no frame has arrived by {time:.4f} s")
        return self._newest[1]

    @property
    def newest_scanned_at(self) -> float | None:
        """When the frame :meth:`newest` last gave was scanned (None before any arrived)."""
        return None if self._newest is None else self._newest[0]


def frame_bytes(frame: NDArray[np.uint16]) -> bytes:
    """A frame as the board sends it: row-major, two bytes a channel, ``high × 32 + low``."""
    values = frame.astype(np.int64).ravel()
    return bytes(np.column_stack([values // 32, values % 32]).astype(np.uint8).ravel())


def frame_from_bytes(data: bytes, rows: int = 32, columns: int = 32) -> NDArray[np.uint16]:
    pairs = np.frombuffer(data, dtype=np.uint8).reshape(-1, 2).astype(np.int64)
    return (pairs[:, 0] * 32 + pairs[:, 1]).reshape(rows, columns).astype(np.uint16)
