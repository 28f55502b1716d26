"""What one needle slot of a carriage pass does, as Shima Seiki colour codes.

An operation is an identity, not only a colour: "knit front, miss back" paints the same 51 as a
plain front knit, and "miss front, miss back" the same 16 as a soft miss, yet they combine
differently. A *soft miss* is a placeholder that gives a pass its slot (a carrier kicked out of
the way, a hook released, a yarn taken out) and yields to any real operation in that slot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final


@dataclass(frozen=True, eq=False)  # compared by identity: see the module's note
class Op:
    name: str
    colour: int
    front: bool = False  # it stitches on the front bed (the presser needs to know)
    back: bool = False


SOFT_MISS: Final = Op("soft miss", 16)
MISS_FRONT: Final = Op("miss front", 216)  # 216/217: the carrier moves on its own
MISS_BACK: Final = Op("miss back", 217)
TUCK_FRONT: Final = Op("tuck front", 11, front=True)
TUCK_BACK: Final = Op("tuck back", 12, back=True)
KNIT_FRONT: Final = Op("knit front", 51, front=True)
KNIT_BACK: Final = Op("knit back", 52, back=True)
XFER_TO_BACK: Final = Op("transfer front to back", 20)
XFER_TO_FRONT: Final = Op("transfer back to front", 30)
SPLIT_TO_BACK: Final = Op("split front to back", 101)
SPLIT_TO_FRONT: Final = Op("split back to front", 102)

# Both beds in one slot, front first (only at quarter-pitch racking, where the needles are offset)
_BOTH: Final[dict[tuple[Op, Op], Op]] = {
    (MISS_FRONT, MISS_BACK): Op("miss front, miss back", 16),
    (MISS_FRONT, TUCK_BACK): Op("miss front, tuck back", 12, back=True),
    (MISS_FRONT, KNIT_BACK): Op("miss front, knit back", 52, back=True),
    (TUCK_FRONT, MISS_BACK): Op("tuck front, miss back", 11, front=True),
    (TUCK_FRONT, TUCK_BACK): Op("tuck front, tuck back", 88, front=True, back=True),
    (TUCK_FRONT, KNIT_BACK): Op("tuck front, knit back", 42, front=True, back=True),
    (KNIT_FRONT, MISS_BACK): Op("knit front, miss back", 51, front=True),
    (KNIT_FRONT, TUCK_BACK): Op("knit front, tuck back", 41, front=True, back=True),
    (KNIT_FRONT, KNIT_BACK): Op("knit front, knit back", 3, front=True, back=True),
}


def combine(first: Op, then: Op, quarter_pitch: bool) -> Op | None:
    """The one operation that does ``first`` and then ``then`` in the same slot, or None."""
    if first is SOFT_MISS:
        return then
    if then is SOFT_MISS:
        return first
    if not quarter_pitch:
        return None
    return _BOTH.get((first, then))


STITCH_OPS: Final[dict[tuple[str, str], Op]] = {
    ("knit", "f"): KNIT_FRONT,
    ("knit", "b"): KNIT_BACK,
    ("tuck", "f"): TUCK_FRONT,
    ("tuck", "b"): TUCK_BACK,
    ("miss", "f"): MISS_FRONT,
    ("miss", "b"): MISS_BACK,
}
