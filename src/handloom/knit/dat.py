"""Shima Seiki DAT: a knitout program as the reference back end (CMU's knitout-to-dat.js) writes
it, byte for byte, and the raster read back.

* Header (0x000–0x1FF, little-endian uint16): x-min 0, y-min 0, x-max, y-max, and 1000 at bytes
  8 and 16; the rest zero.
* 0x200: the reference's 768-byte palette (256 reds, 256 greens, 256 blues,
  ``shima_palette.txt``); zeros to 0x600.
* From 0x600, each row bottom first as (colour, run length) byte pairs, at most 255 long. The
  reference's run counter has two quirks we keep so the bytes agree: a run of exactly 255 (or a
  multiple) followed by another colour is closed by an extra (colour, 0) pair, and a row's last
  pixel is left out when it differs from the one before. Rows always end in the empty margin
  (zeros) right of the option lines, so the second never loses a pixel.

The raster is :mod:`handloom.knit.dat_raster`'s; the passes :mod:`handloom.knit.carriage_passes`'.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from typing import Final

import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.knit.carriage_passes import read_program
from handloom.knit.dat_raster import raster

PALETTE_AT: Final = 0x200
PIXELS_AT: Final = 0x600
MAX_RUN: Final = 255


class DatFormatError(HandloomError):
    """A DAT file does not follow the layout; the message says where."""


@cache
def palette() -> bytes:
    text = files("handloom.knit").joinpath("shima_palette.txt").read_text(encoding="utf-8")
    data = bytes.fromhex(" ".join(ln for ln in text.splitlines() if not ln.startswith("#")))
    if len(data) != 768:
        raise DatFormatError(f"shima_palette.txt holds {len(data)} bytes, not 3 × 256")
    return data


def _row_runs(row: NDArray[np.uint8]) -> bytearray:
    """One row's (colour, run) pairs, counted the way the reference counts them."""
    out = bytearray()
    values = row.tolist()
    colour, run = values[0], 0
    for x, value in enumerate(values):
        if value == colour:
            run += 1
        if value != colour or run == MAX_RUN or x + 1 == len(values):
            out += bytes((colour, run))
            colour = value
            run = 0 if run == MAX_RUN else 1
    return out


def encode_raster(pixels: NDArray[np.uint8]) -> bytes:
    height, width = pixels.shape
    if not (0 < width < 0xFFFF and 0 < height < 0xFFFF):
        raise DatFormatError(f"a {width} × {height} raster does not fit the DAT header")
    header = bytearray(PALETTE_AT)
    struct.pack_into("<4H", header, 0, 0, 0, width - 1, height - 1)
    struct.pack_into("<H", header, 8, 1000)
    struct.pack_into("<H", header, 16, 1000)
    out = header + palette()
    out += bytes(PIXELS_AT - len(out))
    for row in pixels:
        out += _row_runs(row)
    return bytes(out)


def encode(program: str) -> bytes:
    """The DAT of a knitout program, as the reference back end writes it."""
    read = read_program(program)
    return encode_raster(raster(read.passes, read.header))


@dataclass(frozen=True)
class DatImage:
    width: int
    height: int
    pixels: NDArray[np.uint8]  # (height, width), row 0 at the bottom
    palette: bytes


def read_image(data: bytes) -> DatImage:
    """The raster of a DAT file (one the reference or :func:`encode` wrote)."""
    if len(data) < PIXELS_AT:
        raise DatFormatError(f"{len(data)} bytes: shorter than the 0x600-byte header and palette")
    x0, y0, x1, y1 = struct.unpack_from("<4H", data, 0)
    marks = struct.unpack_from("<H", data, 8)[0], struct.unpack_from("<H", data, 16)[0]
    if (x0, y0) != (0, 0) or marks != (1000, 1000):
        raise DatFormatError("the header's origin or its two 1000 marks are wrong")
    width, height = x1 + 1, y1 + 1
    pixels = np.zeros((height, width), dtype=np.uint8)
    body = data[PIXELS_AT:]
    if len(body) % 2:
        raise DatFormatError("the pixel runs end in half a pair")
    x = y = 0
    for i in range(0, len(body), 2):
        colour, run = body[i], body[i + 1]
        if y >= height:
            raise DatFormatError(f"byte {PIXELS_AT + i:#x}: more pixels than the header's size")
        if x + run > width:
            raise DatFormatError(f"row {y}: a run of {run} crosses the row's end at column {x}")
        pixels[y, x : x + run] = colour
        x += run
        if x == width:
            x, y = 0, y + 1
    if (x, y) != (0, height):
        raise DatFormatError(f"the pixels stop at row {y}, column {x} of {height} rows")
    return DatImage(width, height, pixels, data[PALETTE_AT : PALETTE_AT + 768])
