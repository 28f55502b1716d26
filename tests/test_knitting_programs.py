"""Knitting programs: every knitout runs on the virtual SWG091N2 (knitout-interpreter 0.1.8 on
virtual-knitting-machine 0.0.31) with no error and no warning, and the machine knits the stitch
mesh; the DAT files follow the documented layout and decode back to the knitout's passes."""

from __future__ import annotations

import struct

import pytest

from conftest import ROOT
from handloom.design_file import CoverRecord, load_design
from handloom.knit.carriage_passes import OP_COLOURS, operations, passes
from handloom.knit.cover import knit_points
from handloom.knit.dat import (
    BOTTOM_ROWS,
    FIXED,
    LEFT,
    RIGHT,
    TOP_ROWS,
    DatFormatError,
    decode,
    encode,
    read_image,
)
from handloom.knit.programs import LAYERS, check_on_machine, expected_run, knit_cover
from handloom.knit.virtual_machine import KnittingProgramError, run_on_machine
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record


def _knit(hand: str, **cover):
    design, record = load_design(ROOT / "examples" / f"{hand}.json")
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, hand)
    return knit_cover(assembly, knit_points(assembly, shape), CoverRecord(**cover))


@pytest.fixture(scope="module")
def egg_finger():
    design, record = load_design(ROOT / "examples" / "egg.json")
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, "egg")
    assert record.sensors is not None
    return knit_cover(assembly, knit_points(assembly, shape), record.sensors.covers[0])


# Coarse gauges keep these quick; the paper hands' own covers run at full gauge in test_cli_knit.
COVERS = [
    (
        "wing_screw",
        {
            "name": "palm-only",
            "start": "s2",
            "sides": ("palmar",),
            "gauge": (30, 40),
            "sensing": ((10, 14), (30, 14), (30, 11)),
        },
    ),
    (
        "scissors",
        {
            "name": "turned",
            "start": "j6",
            "sides": ("right", "dorsal"),
            "gauge": (30, 40),
            "sensing": ((5, 15),),
        },
    ),
    (
        "water_bottle",
        {
            "name": "palm",
            "palm": ("c1", "c4"),
            "sides": ("dorsal",),
            "gauge": (25, 30),
            "sensing": ((3, 12), (12, 12), (12, 15)),
        },
    ),
    (
        "egg",
        {
            "name": "around",
            "start": "j10",
            "sides": ("left", "palmar", "right", "dorsal", "tip"),
            "gauge": (30, 40),
            "sensing": ((8, 20), (8, 24), (20, 20)),
        },
    ),
]


def test_the_egg_fingers_programs_run_clean_and_knit_the_stitch_mesh(egg_finger):
    runs = check_on_machine(egg_finger)  # raises on any machine warning or count mismatch
    loops, from_nothing, merged = expected_run(egg_finger.mesh)
    for layer in LAYERS:
        run = runs[layer]
        assert (run.yarn_loops, run.from_nothing, run.merged) == (loops, from_nothing, merged)
        assert run.unsecured == 1 and run.left_on_needles == 0
    # the rows layer inlays one fibre per row, the columns layer one carrier per column
    assert set(runs["rows"].loops_by_carrier) == {1, 2}
    assert set(runs["columns"].loops_by_carrier) == {1, 2, 3}


@pytest.mark.parametrize(("hand", "cover"), COVERS, ids=[c["name"] for _, c in COVERS])
def test_other_covers_run_clean(hand, cover):
    knit = _knit(hand, **cover)
    check_on_machine(knit)
    assert len(knit.matrix.points) >= len(cover["sensing"])


def test_the_machine_refuses_broken_programs(egg_finger):
    program = egg_finger.programs["rows"]
    no_release = program.replace("releasehook 1\n", "", 1)
    with pytest.raises(KnittingProgramError, match="refused"):
        run_on_machine(no_release, "no-release.k")
    lines = program.splitlines()
    first_knit = next(i for i, line in enumerate(lines) if line.startswith("knit "))
    needle = int(lines[first_knit].split()[2][1:])
    on_empty = "\n".join([*lines[:first_knit], f"knit - f{needle + 40} 1", *lines[first_knit:]])
    with pytest.raises(KnittingProgramError, match=r"(?i)empty"):
        run_on_machine(on_empty + "\n", "on-empty.k")


def test_knitout_starts_with_its_headers_and_brings_every_carrier_out(egg_finger):
    for layer in LAYERS:
        text = egg_finger.programs[layer]
        lines = text.splitlines()
        assert lines[0] == ";!knitout-2"
        assert ";;Carriers: 1 2 3 4 5 6 7 8 9 10" in lines
        assert ";;Machine: SWG091N2" in lines and ";;Gauge: 15" in lines
        ops = operations(text)
        brought_in = {w[1] for w in ops if w[0] == "inhook"}
        taken_out = {w[1] for w in ops if w[0] == "outhook"}
        assert brought_in == taken_out
        rackings = {int(w[1]) for w in ops if w[0] == "rack"}
        assert rackings <= {-1, 0, 1}


def test_dat_follows_the_documented_layout(egg_finger):
    grouped = passes(egg_finger.programs["rows"])
    data = encode(grouped)
    x0, y0, x1, y1 = struct.unpack_from("<4H", data, 0)
    assert (x0, y0) == (0, 0)
    assert struct.unpack_from("<H", data, 8)[0] == 1000 == struct.unpack_from("<H", data, 16)[0]
    assert data[0x500:0x600] == bytes(0x100)
    slots = max(s for p in grouped for s in p.slots) - min(s for p in grouped for s in p.slots) + 1
    assert x1 + 1 == LEFT + slots + RIGHT
    assert y1 + 1 == BOTTOM_ROWS + FIXED + len(grouped) + FIXED + TOP_ROWS
    body = data[0x600:]
    assert all(0 < body[i + 1] <= 255 for i in range(0, len(body), 2))
    image = read_image(data)  # raises if a run crosses a row or the rows do not add up
    pixels = image.pixels
    for y in range(BOTTOM_ROWS, BOTTOM_ROWS + FIXED):  # three fixed courses before the passes
        assert set(pixels[y, LEFT : LEFT + slots]) in ({216}, {51}, {52})
    for y in range(image.height):  # option-line labels: the line number, or the direction
        if BOTTOM_ROWS <= y < image.height - TOP_ROWS:
            assert pixels[y, 49] in (1, 6, 7) and pixels[y, 47] == 2 and pixels[y, 11] == 20
            assert pixels[y, LEFT + slots + 3 + 2 * 20] == 20
    knit_rows = [y for y in range(image.height) if 51 in set(pixels[y, LEFT : LEFT + slots])]
    assert knit_rows, "knit passes are in the picture"


def test_dat_decodes_to_the_knitouts_passes(egg_finger):
    for layer in LAYERS:
        text = egg_finger.programs[layer]
        grouped = passes(text)
        decoded = decode(egg_finger.dat[layer])
        assert decoded == grouped
        # and, independently of how operations were grouped: the same operations in order
        expected = []
        racking = 0
        for words in operations(text):
            if words[0] == "rack":
                racking = int(words[1])
            elif words[0] in ("knit", "tuck", "xfer", "drop", "miss"):
                needle = words[1] if words[0] in ("xfer", "drop") else words[2]
                bed, n = needle[0], int(needle[1:])
                expected.append((n + racking if bed == "b" else n, OP_COLOURS[(words[0], bed)]))
        flattened = [
            stitch
            for p in decoded
            for stitch in (p.stitches if p.direction != "-" else p.stitches[::-1])
        ]
        assert flattened == expected


def test_damaged_dat_files_are_refused(egg_finger):
    data = egg_finger.dat["rows"]
    with pytest.raises(DatFormatError, match="shorter"):
        read_image(data[:100])
    with pytest.raises(DatFormatError, match="stop at row"):
        read_image(data[:-2])
    broken = bytearray(data)
    broken[8] = 0
    with pytest.raises(DatFormatError, match="1000"):
        read_image(bytes(broken))
