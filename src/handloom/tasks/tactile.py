"""The paper's processing of touch readings (Section V), for simulated and real frames alike.

1. Zero mean: each channel's mean over the first ``baseline_frames`` frames (15 in the paper),
   taken before the hand touches anything, is subtracted from every later frame.
2. Clip at 0: a shift of the fabric can read as negative pressure.
3. p_max: each finger's reading is the largest value over its sensing points, its firmest
   contact. A finger's sensing points are its cover's points in the design's sensor map, so no
   channel is ever typed per hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError

BASELINE_FRAMES = 15  # the paper: "the first fifteen time steps"


class TactileError(HandloomError):
    """A sensor map or a frame that the processing cannot use; the message says which."""


@dataclass(frozen=True)
class Patch:
    """One finger's sensing points: its cover's (row channel, column channel) pairs."""

    name: str
    rows: tuple[int, ...]
    columns: tuple[int, ...]


def patches(sensor_map: dict[str, Any]) -> tuple[Patch, ...]:
    """Each cover of the sensor map as one finger's patch, in the map's cover order."""
    try:
        names = [str(c["name"]) for c in sensor_map["covers"]]
        points: dict[str, list[tuple[int, int]]] = {n: [] for n in names}
        for index, point in enumerate(sensor_map["points"]):
            cover = str(point["cover"])
            if cover not in points:
                raise TactileError(f"sensor map: points[{index}] is on cover {cover!r}, not listed")
            points[cover].append((int(point["row_channel"]), int(point["column_channel"])))
    except (KeyError, TypeError, ValueError) as problem:
        raise TactileError(f"sensor map: missing or malformed field {problem}") from None
    out = []
    for name in names:
        if points[name]:
            rows, columns = zip(*points[name], strict=True)
            out.append(Patch(name, tuple(rows), tuple(columns)))
    if not out:
        raise TactileError("sensor map: no sensing points, so no finger can feel anything")
    return tuple(out)


@dataclass
class TactileProcessor:
    """Feed it every frame in order; it gives each finger's p_max once it has its baseline."""

    patches: tuple[Patch, ...]
    baseline_frames: int = BASELINE_FRAMES
    _sum: NDArray[np.float64] | None = field(default=None, repr=False)
    _count: int = 0
    _zero: NDArray[np.float64] | None = field(default=None, repr=False)
    _checked: tuple[int, ...] = ()
    # Every finger's points as indices into the flattened frame, finger after finger, and where
    # each finger's run starts: p_max is one numpy reduction over them a frame.
    _points: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, np.intp), repr=False)
    _starts: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, np.intp), repr=False)
    _zero_points: NDArray[np.float64] | None = field(default=None, repr=False)

    def _check(self, shape: tuple[int, ...]) -> None:
        for p in self.patches:
            if max(p.rows) >= shape[0] or max(p.columns) >= shape[1]:
                raise TactileError(
                    f"finger {p.name}: channel ({max(p.rows)}, {max(p.columns)}) is outside "
                    f"the {shape[0]} × {shape[1]} frame"
                )
        self._checked = shape
        flat = [np.asarray(p.rows, np.intp) * shape[1] + np.asarray(p.columns, np.intp)
                for p in self.patches]  # fmt: skip
        self._points = np.concatenate(flat)
        self._starts = np.cumsum([0] + [len(f) for f in flat[:-1]]).astype(np.intp)
        if self._zero is not None:
            self._zero_points = self._zero.ravel()[self._points]

    @property
    def fingers(self) -> list[str]:
        return [p.name for p in self.patches]

    @property
    def ready(self) -> bool:
        """True once the baseline frames are in."""
        return self._zero is not None

    def rezero(self) -> None:
        """Take the baseline again from the next ``baseline_frames`` frames (p_max is zero
        while it is taken)."""
        self._sum, self._count, self._zero, self._zero_points = None, 0, None, None

    def _baseline(self, frame: NDArray[np.generic]) -> tuple[NDArray[Any], bool]:
        """The frame, checked; while the baseline is being taken it is added to it (and False)."""
        values = np.asarray(frame)
        if values.ndim != 2:
            raise TactileError(f"a frame is rows × columns; this one has shape {values.shape}")
        if values.shape != self._checked:
            self._check(values.shape)
        if self._zero is not None:
            return values, True
        as_float = values.astype(np.float64)
        self._sum = as_float if self._sum is None else self._sum + as_float
        self._count += 1
        if self._count >= self.baseline_frames:
            self._zero = self._sum / self._count
            self._zero_points = self._zero.ravel()[self._points]
        return values, False

    def process(self, frame: NDArray[np.generic]) -> NDArray[np.float64]:
        """Each finger's p_max for ``frame`` (raw units above its baseline; zeros while the
        baseline is being taken)."""
        values, ready = self._baseline(frame)
        if not ready:
            return np.zeros(len(self.patches))
        assert self._zero_points is not None
        # Zero mean at the fingers' points only, each finger's maximum, clipped at 0: the same
        # numbers as zeroing and clipping the whole frame, for the channels p_max reads.
        zeroed = values.ravel()[self._points] - self._zero_points  # float64, as the zero is
        p_max = np.maximum.reduceat(zeroed, self._starts)
        return np.maximum(p_max, 0.0, out=p_max)  # clipping before the maximum or after: the same

    def pressure(self, frame: NDArray[np.generic]) -> NDArray[np.float64]:
        """Steps 1 and 2 for every channel of ``frame``: raw units above its baseline, clipped
        at 0 (zeros while the baseline is being taken). Feed a processor one or the other."""
        values, ready = self._baseline(frame)
        if not ready:
            return np.zeros(values.shape)
        assert self._zero is not None
        return np.clip(values.astype(np.float64) - self._zero, 0.0, None)
