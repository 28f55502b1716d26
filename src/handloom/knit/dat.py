"""Shima Seiki DAT: carriage passes as an indexed-colour raster, encoded and decoded.

The layout is the one CMU's knitout-to-dat.js writes (documented in docs/knitting.md):

* header (0x000–0x1FF, little-endian uint16): x-min 0, y-min 0, x-max, y-max, and 1000 at bytes
  8 and 16; a 768-byte palette at 0x200 (256 reds, 256 greens, 256 blues), zeros to 0x600;
  from there the pixels as (colour, run length) byte pairs, bottom row first, runs within a
  row and at most 255 long.
* width 55 + slots + 55; height 8 + passes + 5 + 6. From the bottom: 5 empty rows, three fixed
  start courses, one row per pass, three fixed end courses, then a top band (a row of colour 1
  over the slots and 5 beyond, and the needle position in column 48).
* a pass row: its operations' colours at column 55 + slot − first slot, stopping marks (13) just
  outside them, and 20 option lines a side: line o's label (o; on line 1 the direction: 7 left,
  6 right, 1 none) at 51 − 2o on the left and 55 + W + 3 + 2o on the right, its value one column
  toward the outside. R3 carrier (255 none), R5 1 on transfers, R6 stitch number, R9 1, R10 yarn
  in (carrier) / out (100 + carrier), R15 hook (10 in, 90 release, 20 out); L2/L4 racking.

The palette only colours the picture in Shima's software; the machine reads the indices.
"""

from __future__ import annotations

import colorsys
import struct
from dataclasses import dataclass
from typing import Final, Literal

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.knit.carriage_passes import Pass

LEFT: Final = 55
RIGHT: Final = 55
BOTTOM_ROWS: Final = 5
FIXED: Final = 3
TOP_ROWS: Final = 8
STOP: Final = 13
DIRECTION_CODE: Final = {"-": 7, "+": 6, None: 1}
HOOK_CODE: Final = {"in": 10, "release": 90, "out": 20}
NO_CARRIER: Final = 255
STITCH_NUMBER: Final = 5
PIXELS_AT: Final = 0x600


class DatFormatError(HandloomError):
    """A DAT file does not follow the layout; the message says where."""


def _palette() -> bytes:
    rgb = [colorsys.hsv_to_rgb((i * 0.618) % 1.0, 0.6, 0.95) for i in range(256)]
    rgb[0] = (1.0, 1.0, 1.0)
    channels = [bytes(round(c[k] * 255) for c in rgb) for k in range(3)]
    return b"".join(channels)


def _left(o: int) -> tuple[int, int]:
    return 51 - 2 * o, 50 - 2 * o  # label, value


def _right(o: int, slots: int) -> tuple[int, int]:
    return LEFT + slots + 3 + 2 * o, LEFT + slots + 4 + 2 * o


def _carrier_code(carriers: tuple[int, ...], kind: str) -> int:
    if not carriers:
        return NO_CARRIER if kind == "knit" else 0
    if len(carriers) > 1:
        raise DatFormatError("a pass with several carriers at once cannot be written to DAT here")
    return carriers[0]


def _racking_options(racking: int) -> dict[str, int]:
    if racking >= 1:
        return {"L4": 11, "L2": racking - 1}
    return {"L4": 10, "L2": -racking}


def _row(
    image: NDArray[np.uint8], y: int, slots: int, direction: str | None, options: dict[str, int]
) -> None:
    for o in range(1, 21):
        (label_l, value_l), (label_r, value_r) = _left(o), _right(o, slots)
        label = DIRECTION_CODE[direction] if o == 1 else o
        image[y, label_l] = label
        image[y, label_r] = label
        if f"L{o}" in options:
            image[y, value_l] = options[f"L{o}"]
        if f"R{o}" in options:
            image[y, value_r] = options[f"R{o}"]


def encode(passes: list[Pass]) -> bytes:
    used = [s for p in passes for s in p.slots]
    if not used:
        raise DatFormatError("the program makes no stitches")
    first, last = min(used), max(used)
    slots = last - first + 1
    width = LEFT + slots + RIGHT
    height = BOTTOM_ROWS + FIXED + len(passes) + FIXED + TOP_ROWS
    image = np.zeros((height, width), dtype=np.uint8)
    fixed = {"R3": NO_CARRIER, "R9": 1, "L4": 10}
    for i, (colour, direction) in enumerate(((216, "+"), (51, "-"), (52, "+"))):
        y = BOTTOM_ROWS + i
        image[y, LEFT : LEFT + slots] = colour
        _row(image, y, slots, direction, fixed)
    y0 = BOTTOM_ROWS + FIXED
    for i, p in enumerate(passes):
        y = y0 + i
        options = {"R9": 1, **_racking_options(p.racking)}
        options["R3"] = _carrier_code(p.carriers, p.kind)
        if p.kind == "xfer":
            options["R5"] = 1
            options["R6"] = 0
        elif p.kind == "knit":
            options["R6"] = STITCH_NUMBER
        else:
            assert p.hook is not None
            options["R15"] = HOOK_CODE[p.hook]
            if p.hook == "in":
                options["R10"] = p.carriers[0]
            elif p.hook == "out":
                options["R10"] = 100 + p.carriers[0]
        for slot, colour in p.stitches:
            image[y, LEFT + slot - first] = colour
        if p.stitches:
            image[y, LEFT + p.slots[0] - first - 1] = STOP
            image[y, LEFT + p.slots[-1] - first + 1] = STOP
        _row(image, y, slots, p.direction, options)
    y_end = y0 + len(passes)
    for i, (colour, direction) in enumerate(((51, "-"), (52, "+"), (3, "-"))):
        y = y_end + i
        image[y, LEFT : LEFT + slots] = colour
        options = dict(fixed)
        if i == 0:
            options["R5"] = 2
        if i == 2:
            options.update({"L3": 1, "R7": 11})
        _row(image, y, slots, direction, options)
    band = y_end + FIXED + 1
    image[band, LEFT - 5 : LEFT + slots + 5] = 1
    image[band, 48] = first % 100
    image[band + 1, 48] = first // 100
    header = bytearray(0x200)
    struct.pack_into("<4H", header, 0, 0, 0, width - 1, height - 1)
    struct.pack_into("<H", header, 8, 1000)
    struct.pack_into("<H", header, 16, 1000)
    out = bytearray(header) + _palette()
    out += bytes(PIXELS_AT - len(out))  # 0x500–0x5FF stay zero
    for row in image:
        x = 0
        while x < width:
            colour, run = row[x], 1
            while x + run < width and row[x + run] == colour and run < 255:
                run += 1
            out += bytes((int(colour), run))
            x += run
    return bytes(out)


@dataclass(frozen=True)
class DatImage:
    width: int
    height: int
    pixels: NDArray[np.uint8]  # (height, width), row 0 at the bottom
    palette: bytes


def read_image(data: bytes) -> DatImage:
    if len(data) < PIXELS_AT:
        raise DatFormatError(f"{len(data)} bytes: shorter than the 0x600-byte header and palette")
    x0, y0, x1, y1 = struct.unpack_from("<4H", data, 0)
    if (
        (x0, y0) != (0, 0)
        or struct.unpack_from("<H", data, 8)[0] != 1000
        or (struct.unpack_from("<H", data, 16)[0] != 1000)
    ):
        raise DatFormatError("the header's origin or its two 1000 marks are wrong")
    width, height = x1 + 1, y1 + 1
    pixels = np.zeros((height, width), dtype=np.uint8)
    body = data[PIXELS_AT:]
    if len(body) % 2:
        raise DatFormatError("the pixel runs end in half a pair")
    x = y = 0
    for i in range(0, len(body), 2):
        colour, run = body[i], body[i + 1]
        if run == 0 or x + run > width:
            raise DatFormatError(f"row {y}: a run of {run} crosses the row's end at column {x}")
        if y >= height:
            raise DatFormatError("more pixels than the header's size")
        pixels[y, x : x + run] = colour
        x += run
        if x == width:
            x, y = 0, y + 1
    if (x, y) != (0, height):
        raise DatFormatError(f"the pixels stop at row {y}, column {x} of {height} rows")
    return DatImage(width, height, pixels, data[0x200:0x500])


def decode(data: bytes) -> list[Pass]:
    """The passes a DAT file holds (the fixed start and end courses left out)."""
    image = read_image(data)
    slots = image.width - LEFT - RIGHT
    passes_count = image.height - BOTTOM_ROWS - 2 * FIXED - TOP_ROWS
    band = BOTTOM_ROWS + FIXED + passes_count + FIXED + 1
    px = image.pixels
    first = int(px[band, 48]) + 100 * int(px[band + 1, 48])
    by_code = {v: k for k, v in DIRECTION_CODE.items()}
    hooks: dict[int, Literal["in", "release", "out"]] = {10: "in", 90: "release", 20: "out"}
    result = []
    for i in range(passes_count):
        y = BOTTOM_ROWS + FIXED + i
        row = px[y]
        options = {}
        for o in range(1, 21):
            options[f"L{o}"] = int(row[_left(o)[1]])
            options[f"R{o}"] = int(row[_right(o, slots)[1]])
        code = int(row[_left(1)[0]])
        if code not in by_code or int(row[_right(1, slots)[0]]) != code:
            raise DatFormatError(f"pass row {y}: direction marks {code} do not agree")
        direction: Literal["+", "-"] | None = by_code[code]  # type: ignore[assignment]
        racking = options["L2"] + 1 if options["L4"] == 11 else -options["L2"]
        stitches = tuple(
            (first + x, int(row[LEFT + x])) for x in range(slots) if row[LEFT + x] not in (0, STOP)
        )
        carrier = options["R3"]
        carriers = () if carrier in (0, NO_CARRIER) else (carrier,)
        if options["R15"]:
            result.append(Pass("hook", None, racking, carriers, (), hooks[options["R15"]]))
        elif options["R5"] == 1:
            result.append(Pass("xfer", None, racking, (), stitches))
        else:
            result.append(Pass("knit", direction, racking, carriers, stitches))
    return result
