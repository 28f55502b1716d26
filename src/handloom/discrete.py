"""Where a continuous value becomes a discrete one (a course, a needle, a stitch count, the patch
a stitch lies on), rounded in one place, so that the last bit of a float never decides.

Geometry puts values exactly on rounding boundaries by design: a 20 mm side of a finger is 11
stitches of 100/55 mm, so a cover wrapping three sides, laid out centred, has its edges at
±16.5 stitch widths, and a stitch centre lands exactly on the line between two sides. Whether
such a value comes out a hair below or above the boundary depends on the order of the float
operations, which a library's patch release or the processor changes.

So every rounding here has a stated tolerance, :data:`TOLERANCE` (1e-6 mm: the design file
keeps cage vertices to 1e-6 mm, far finer than a yarn or a printer can tell). A value within it
of a boundary *is on* the boundary, and a tie goes one fixed way: up (to the larger index) when
rounding, to the caller's preference and then the first candidate when choosing the least.
A result then only flips where a value
is :data:`TOLERANCE` short of a boundary (its *flip point*), where nothing in the geometry puts
it: inputs perturbed by far less than the tolerance give the same stitches, needles and programs.

:func:`watch` records each rounding whose value sits within :data:`MARGIN` of its flip point,
naming the value, so a test can say which value of which cover is unstable rather than only
that bytes differ. It observes and never changes a result.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

TOLERANCE: Final = 1e-6  # mm: values this close to a rounding boundary are on it (a tie)
MARGIN: Final = 1e-7  # mm: a value this close to a flip point is unstable (see watch)
# mm: a value written to a file's decimal places flips only if its last bits move it this far
# (a perturbation of MARGIN would flip one in ten written to 1e-6 mm; the file's last digit is
# no stitch)
LAST_BITS: Final = 1e-10

Label = str | Callable[[], str]


@dataclass(frozen=True)
class Rounding:
    """A rounding whose value sits within :data:`MARGIN` of the point where it flips."""

    what: str  # which value: "cover finger3: course 12, left edge"
    value: float  # the continuous value (mm)
    boundary: float  # the rounding boundary it is near (mm)
    flip: float  # where the result changes: TOLERANCE from the boundary (mm)
    result: int | str  # what it rounded to

    def __str__(self) -> str:
        return (
            f"{self.what}: {self.value!r} mm is {abs(self.value - self.flip):.1e} mm from "
            f"{self.flip!r}, where its rounding (boundary {self.boundary!r}, tolerance "
            f"{TOLERANCE:g} mm) flips from {self.result}"
        )


_watching: ContextVar[list[Rounding] | None] = ContextVar("handloom_discrete_watch", default=None)


@contextmanager
def watch() -> Iterator[list[Rounding]]:
    """Collect, while inside, every rounding within MARGIN of its flip point."""
    found: list[Rounding] = []
    token = _watching.set(found)
    try:
        yield found
    finally:
        _watching.reset(token)


def _note(what: Label, value: float, boundary: float, flip: float, result: int | str) -> None:
    found = _watching.get()
    if found is not None:
        text = what() if callable(what) else what
        found.append(Rounding(text, value, boundary, flip, result))


def _positive(step: float) -> None:
    if not step > 0:
        raise ValueError(f"a rounding grid must be positive, not {step!r}")


def nearest(value: float, step: float = 1.0, what: Label = "a value") -> int:
    """The index ``k`` of the multiple ``k * step`` nearest ``value`` (mm); a value within
    :data:`TOLERANCE` of half-way between two goes to the larger."""
    _positive(step)
    shifted = (value + TOLERANCE) / step + 0.5
    index = math.floor(shifted)
    if _watching.get() is not None:
        edge = round(shifted)
        if abs(shifted - edge) * step < MARGIN:
            boundary = (edge - 0.5) * step
            _note(what, value, boundary, boundary - TOLERANCE, index)
    return index


def floor_index(value: float, step: float = 1.0, what: Label = "a value") -> int:
    """The index ``k`` of the largest multiple ``k * step`` not above ``value`` (mm); a value
    within :data:`TOLERANCE` below a multiple is on it."""
    _positive(step)
    shifted = (value + TOLERANCE) / step
    index = math.floor(shifted)
    if _watching.get() is not None:
        edge = round(shifted)
        if abs(shifted - edge) * step < MARGIN:
            _note(what, value, edge * step, edge * step - TOLERANCE, index)
    return index


def exceeds(value: float, limit: float, what: Label = "a value") -> bool:
    """Whether ``value`` is above ``limit`` (mm) by more than :data:`TOLERANCE`: a value within
    it of the limit is at the limit."""
    flip = limit + TOLERANCE
    if _watching.get() is not None and abs(value - flip) < MARGIN:
        _note(what, value, limit, flip, "above" if value > flip else "not above")
    return value > flip


def to_decimals(
    values: ArrayLike, decimals: int, what: str | Callable[[int], str] = "value"
) -> NDArray[np.float64]:
    """``values`` (mm) written to ``decimals`` places, as the design file stores them (numpy's
    rounding, which scales, rounds halves to even and scales back). Watched, a value within
    :data:`LAST_BITS` of half-way between two written values is noted."""
    array = np.asarray(values, dtype=np.float64)
    written: NDArray[np.float64] = np.round(array, decimals)
    if _watching.get() is not None:
        half = 0.5 * 10.0**-decimals
        flat, out = array.reshape(-1), written.reshape(-1)
        for i in np.flatnonzero(np.abs(np.abs(flat - out) - half) < LAST_BITS):
            boundary = float(out[i] + np.copysign(half, flat[i] - out[i]))
            label = what(int(i)) if callable(what) else f"{what} [{int(i)}]"
            _note(label, float(flat[i]), boundary, boundary, repr(float(out[i])))
    return written


def half_up(numerator: int, denominator: int) -> int:
    """``numerator / denominator`` rounded to the nearest integer, halves up, exactly: a grid
    counted in whole stitches never meets a float."""
    if denominator <= 0:
        raise ValueError(f"half_up needs a positive denominator, not {denominator}")
    return (2 * numerator + denominator) // (2 * denominator)


def first_least(
    costs: NDArray[np.float64],
    what: Callable[[int], str] | None = None,
    prefer: NDArray[np.float64] | None = None,
) -> NDArray[np.int64]:
    """For each row of ``costs`` (n, m; mm), the column whose cost is within :data:`TOLERANCE`
    of the row's least; among such ties the one of least ``prefer`` (m,), if given, and then the
    earliest."""
    costs = np.asarray(costs, dtype=np.float64)
    least = costs.min(axis=1, keepdims=True)
    tied = costs <= least + TOLERANCE
    if prefer is not None:
        rank = np.where(tied, np.asarray(prefer, dtype=np.float64)[None, :], np.inf)
        tied &= rank <= rank.min(axis=1, keepdims=True)
    chosen: NDArray[np.int64] = np.argmax(tied, axis=1).astype(np.int64)
    if _watching.get() is not None:
        # a candidate near the edge of the tie band falls in or out of it under a perturbation
        near = np.abs(costs - (least + TOLERANCE)) < MARGIN
        for row in np.flatnonzero(near.any(axis=1)):
            column = int(np.flatnonzero(near[row])[0])
            label = what(int(row)) if what is not None else f"choice {int(row)}"
            _note(
                f"{label}, candidate {column}",
                float(costs[row, column]),
                float(least[row, 0]),
                float(least[row, 0]) + TOLERANCE,
                f"candidate {int(chosen[row])}",
            )
    return chosen


def first_least_of(values: list[float], what: Label = "a choice") -> int:
    """The index of the least of ``values`` (mm); a tie within TOLERANCE goes to the first."""
    text = what if callable(what) else (lambda: str(what))
    return int(first_least(np.array([values], dtype=np.float64), lambda _: text())[0])
