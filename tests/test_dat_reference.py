"""Our DAT is the reference back end's (CMU's knitout-to-dat.js), byte for byte: header,
palette and raster. The truth is the reference's own output, committed in
tests/data/reference_dat by tests/regenerate_reference_dat.py (the paper hands' programs, coarse
covers, covers on random designs and random knitout). Where Node and the reference script are
here (``KNITOUT_TO_DAT``), the programs handloom writes now and more random knitout are also run
through it live."""

from __future__ import annotations

import numpy as np
import pytest

import reference_back_end
from handloom.knit.carriage_passes import KnitoutSyntaxError, read_program
from handloom.knit.dat import encode, read_image
from handloom.knit.dat_raster import BOTTOM_ROWS, FIXED, LEFT_SPACE
from handloom.knit.knitout import KnitSettings, KnitSettingsError
from handloom.knit.virtual_machine import run_on_machine
from random_knitout import random_knitout
from reference_dat_cases import (
    COVERS,
    STITCH_NUMBER_COVER,
    committed,
    handloom_programs,
    knit_coarse,
    read_case,
)

CASES = committed()
REGENERATE = "rerun tests/regenerate_reference_dat.py with KNITOUT_TO_DAT set (make reference-dat)"


def _where_they_differ(ours: bytes, reference: bytes) -> str:
    """The first difference, said as a DAT reader would: header, palette, or pixel row."""
    if len(ours) < 0x600 or len(reference) < 0x600 or ours[:0x600] != reference[:0x600]:
        at = next(i for i, (a, b) in enumerate(zip(ours, reference, strict=False)) if a != b)
        part = "header" if at < 0x200 else "palette"
        return (
            f"the {part} differs at byte {at:#x}: ours {ours[at]}, the reference's {reference[at]}"
        )
    a, b = read_image(ours), read_image(reference)
    if a.pixels.shape != b.pixels.shape:
        return f"ours is {a.width} × {a.height}, the reference's {b.width} × {b.height}"
    y = int(np.nonzero((a.pixels != b.pixels).any(axis=1))[0][0])
    x = np.nonzero(a.pixels[y] != b.pixels[y])[0]
    return (f"row {y} differs in columns {x.tolist()[:12]}: ours {a.pixels[y, x].tolist()[:12]}, "
            f"the reference's {b.pixels[y, x].tolist()[:12]}")  # fmt: skip


def _assert_same(ours: bytes, reference: bytes, name: str) -> None:
    if ours != reference:
        pytest.fail(f"{name}: our DAT is not the reference back end's: "
                    f"{_where_they_differ(ours, reference)}")  # fmt: skip


def test_the_reference_data_covers_every_kind_of_program():
    kinds = {name.split("-")[0] for name in CASES}
    assert kinds == {"paper", "cover", "property", "random"}
    assert sum(name.startswith("paper-") for name in CASES) == 18  # 9 covers, two layers each
    # the reference closes a 255-long run that another colour follows with a (colour, 0) pair
    dats = [read_case(name)[1][0x600:] for name in CASES if name.startswith("random-")]
    assert any(0 in data[1::2] for data in dats)


def test_knitout_the_encoder_does_not_take_is_refused_with_its_line():
    head = ";!knitout-2\n;;Carriers: 1 2 3 4 5 6 7 8 9 10\n"
    with pytest.raises(KnitoutSyntaxError, match="line 4: 'fs3': sliders"):
        encode(head + "in 1\nknit + fs3 1\nout 1\n")
    with pytest.raises(KnitoutSyntaxError, match="line 4: 'x' is not a direction"):
        encode(head + "in 1\nknit x f3 1\nout 1\n")
    with pytest.raises(KnitoutSyntaxError, match=r"carrier\(s\) 1 still in"):
        encode(head + "in 1\nknit + f3 1\n")
    with pytest.raises(KnitoutSyntaxError, match="Carriers"):
        encode(";!knitout-2\n;;Carriers: 1 2 3\nin 1\n")


@pytest.mark.parametrize("name", CASES)
def test_our_dat_is_the_reference_back_ends(name):
    knitout, reference = read_case(name)
    _assert_same(encode(knitout), reference, name)


def test_the_reference_data_holds_the_programs_handloom_writes_now():
    """When handloom's knitout changes, the reference data must be made again: otherwise the
    encoder is no longer checked on what it really writes."""
    stale = []
    for name, program in handloom_programs():
        if name not in CASES or read_case(name)[0] != program:
            stale.append(name)
    assert not stale, f"knitout changed for {', '.join(stale)}: {REGENERATE}"


def test_the_stitch_number_reaches_the_knitout_and_every_knitting_pass():
    hand, cover = COVERS[STITCH_NUMBER_COVER]
    knit = knit_coarse(hand, KnitSettings(stitch_number=7), **cover)
    default = knit_coarse(hand, **cover)
    for layer in ("rows", "columns"):
        program = knit.programs[layer]
        lines = program.splitlines()
        assert lines.index("x-stitch-number 7") < lines.index("inhook 1")
        assert "x-stitch-number 5" in default.programs[layer].splitlines()
        run_on_machine(program, f"stitch7-{layer}.k")  # the virtual machine takes the extension
        read = read_program(program)
        image = read_image(knit.dat[layer])
        slots = image.width - 2 * LEFT_SPACE
        stitch_line = LEFT_SPACE + slots + 4 + 2 * 6  # R6, the stitch number
        rows = image.pixels[BOTTOM_ROWS + FIXED : BOTTOM_ROWS + FIXED + len(read.passes)]
        for p, row in zip(read.passes, rows, strict=True):
            assert row[stitch_line] == (0 if p.type == "xfer" else 7), p
        assert knit.dat[layer] != default.dat[layer]
        name = f"cover-{hand}-{knit.file_stem(layer)}-stitch7"
        _assert_same(knit.dat[layer], read_case(name)[1], name)


def test_a_stitch_number_a_dat_cannot_hold_is_refused():
    with pytest.raises(KnitSettingsError, match="stitch number 256"):
        KnitSettings(stitch_number=256)


def _live() -> None:
    why = reference_back_end.unavailable()
    if why:
        pytest.skip(f"no live check against the reference back end: {why}")


def test_live_the_programs_handloom_writes_now_are_the_reference_back_ends():
    _live()
    for name, program in handloom_programs():
        _assert_same(encode(program), reference_back_end.reference_dat(program, name), name)


def test_live_random_knitout_is_the_reference_back_ends():
    _live()
    for seed in range(100, 130):
        program = random_knitout(seed)
        name = f"random-knitout-{seed}"
        _assert_same(encode(program), reference_back_end.reference_dat(program, name), name)
