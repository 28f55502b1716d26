"""Knitting programs: every knitout runs on the virtual SWG091N2 (knitout-interpreter 0.1.8 on
virtual-knitting-machine 0.0.31) with no error and no warning, and the machine knits the stitch
mesh; the DAT files follow the documented layout and show every knitout operation in order.
(That they are the reference back end's, byte for byte, is tests/test_dat_reference.py.)"""

from __future__ import annotations

import math
import struct

import pytest

from conftest import ROOT
from handloom.design_file import CoverRecord, load_design
from handloom.knit.carriage_passes import operations, read_program
from handloom.knit.cover import knit_points
from handloom.knit.dat import DatFormatError, palette, read_image
from handloom.knit.dat_raster import BOTTOM_ROWS, FIXED, LEFT_SPACE, RIGHT_SPACE, STOP, TOP_ROWS
from handloom.knit.machine_ops import STITCH_OPS, XFER_TO_BACK, XFER_TO_FRONT
from handloom.knit.programs import LAYERS, check_on_machine, expected_run, knit_cover
from handloom.knit.virtual_machine import KnittingProgramError, run_on_machine
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record
from reference_dat_cases import COVERS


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


def test_a_machine_run_leaves_pythons_typing_as_it_found_it(egg_finger):
    """The run lists each protocol's members once (Python 3.11 lists them at every isinstance)
    only while it runs, a refused run too."""
    import typing

    own = typing._get_protocol_attrs  # type: ignore[attr-defined]
    run_on_machine(egg_finger.programs["rows"], "rows.k")
    assert typing._get_protocol_attrs is own  # type: ignore[attr-defined]
    with pytest.raises(KnittingProgramError):
        run_on_machine(egg_finger.programs["rows"].replace("releasehook 1\n", "", 1), "x.k")
    assert typing._get_protocol_attrs is own  # type: ignore[attr-defined]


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
    data = egg_finger.dat["rows"]
    read = read_program(egg_finger.programs["rows"])
    x0, y0, x1, y1 = struct.unpack_from("<4H", data, 0)
    assert (x0, y0) == (0, 0)
    assert struct.unpack_from("<H", data, 8)[0] == 1000 == struct.unpack_from("<H", data, 16)[0]
    assert data[0x200:0x500] == palette() and data[0x500:0x600] == bytes(0x100)
    used = [s for p in read.passes for s in p.slots]
    slots = max(used) - min(used) + 1
    assert x1 + 1 == LEFT_SPACE + slots + RIGHT_SPACE
    assert y1 + 1 == BOTTOM_ROWS + FIXED + len(read.passes) + FIXED + TOP_ROWS
    image = read_image(data)  # raises if a run crosses a row or the rows do not add up
    px = image.pixels
    fixed = [*range(BOTTOM_ROWS, BOTTOM_ROWS + FIXED),
             *range(image.height - TOP_ROWS - FIXED, image.height - TOP_ROWS)]  # fmt: skip
    for y, colour in zip(fixed, (216, 51, 52, 51, 52, 3), strict=True):
        assert set(px[y, LEFT_SPACE : LEFT_SPACE + slots]) == {colour}
        assert px[y, LEFT_SPACE - 1] == px[y, LEFT_SPACE + slots] == STOP
    band = image.height - TOP_ROWS + 1
    assert set(px[band, LEFT_SPACE - 5 : LEFT_SPACE + slots + 5]) == {1}
    assert px[band, 48] + 100 * px[band + 1, 48] == math.floor((540 - slots) / 2 + 0.5)  # centred
    right = LEFT_SPACE + slots + 4
    carriage = "+"
    for i, p in enumerate(read.passes):
        row = px[BOTTOM_ROWS + FIXED + i]
        runs = p.direction  # a drop runs the way the carriage can go; a transfer has no way
        if not runs and p.type != "xfer":
            runs = "-" if carriage == "+" else "+"
        assert row[49] == row[right + 1] == {"-": 7, "+": 6, "": 1}[runs]
        assert row[47] == 2 and row[11] == 20 and row[right + 39] == 20  # option-line labels
        assert row[right + 10] == (1 if p.type == "xfer" else 2 if runs == carriage else 0)  # R5
        assert row[right + 30] == {None: 0, "in": 10, "release": 90, "out": 20}[p.hook]  # R15
        carriage = runs or carriage


def test_dat_shows_every_knitout_operation_in_order(egg_finger):
    """Read from the knitout alone, not from our passes: each knit, tuck, miss, drop and transfer
    paints its colour in its slot, on the row of the one before or a later one."""
    for layer in LAYERS:
        text = egg_finger.programs[layer]
        image = read_image(egg_finger.dat[layer])
        px = image.pixels
        ops = operations(text)
        first = min(int(w[1 if w[0] in ("xfer", "drop") else 2][1:])
                    for w in ops if w[0] in ("knit", "tuck", "xfer", "drop"))  # fmt: skip
        row, racking, found = BOTTOM_ROWS + FIXED, 0, 0
        for words in ops:
            if words[0] == "rack":
                racking = int(words[1])
                continue
            if words[0] not in ("knit", "tuck", "miss", "xfer", "drop"):
                continue
            needle = words[1] if words[0] in ("xfer", "drop") else words[2]
            bed, n = needle[0], int(needle[1:])
            if words[0] == "xfer":
                colour = (XFER_TO_BACK if bed == "f" else XFER_TO_FRONT).colour
            else:
                colour = STITCH_OPS[("knit" if words[0] == "drop" else words[0], bed)].colour
            column = LEFT_SPACE + (n + racking if bed == "b" else n) - first
            while row < image.height - TOP_ROWS - FIXED and px[row, column] != colour:
                row += 1
            assert row < image.height - TOP_ROWS - FIXED, f"{layer}: {' '.join(words)} is missing"
            found += 1
        assert found > 1000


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


def test_a_program_run_again_in_the_process_is_not_run_again(egg_finger, monkeypatch):
    """The machine's runs are kept by the program's text: the second check of the same cover
    starts no process and gives the same runs, each a copy of its own."""
    from handloom.knit import programs

    first = programs.check_all_on_machine([egg_finger])[egg_finger.record.name]

    def no_pool(*args, **kwargs):
        raise AssertionError("a kept program was run again")

    monkeypatch.setattr(programs, "ProcessPoolExecutor", no_pool)
    again = programs.check_all_on_machine([egg_finger])[egg_finger.record.name]
    assert again == first
    assert isinstance(again, dict) and isinstance(first, dict)
    again["rows"].loops_by_carrier[1] = -1  # a holder changing its copy changes no other
    assert programs.check_all_on_machine([egg_finger])[egg_finger.record.name] == first
