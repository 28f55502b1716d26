"""A finger whose rigid run is too long for the printer (a solid section of many segments) is
built in pieces that fit, cut between its segments and joined by glued dowel pins clear of its
cable channels; a short one stays whole; the joint before the run keeps its range."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import trimesh

from handloom.grammar.derivation import derive
from handloom.grammar.design import Design, Step
from handloom.grammar.rules import reference_grammar
from handloom.make.build import build
from handloom.parts.assembly import assemble
from handloom.parts.dimensions import PRINTERS, Printer
from handloom.parts.print_parts import print_parts
from handloom.parts.split_faces import shaft_units


def s(rule: str, at: str, **options: str | int) -> Step:
    return Step(rule=rule, at=at, **options)  # type: ignore[arg-type]


@cache
def long_finger(solids: int) -> Design:
    """One knuckle beside the wrist, a driven joint, then an adapter and ``solids`` solid
    segments (30 mm each): a rigid run of 8 + 30 × ``solids`` mm after the joint."""
    steps = [
        s("Rp1", "W0", side="up"),
        s("Rp3", "W0", side="right"),
        s("Rp7", "C1"),
        s("Rf3", "n2"),
        s("Rf8", "B3", turn=0),
        s("Rf13", "Q4"),
        *(s("Rf14", f"S{k}") for k in range(5, 5 + solids - 1)),
        s("Rf15", f"S{5 + solids - 1}"),
        s("Rf2", "P"),
    ]
    return derive(reference_grammar(), steps)


MINI = PRINTERS["prusa-mini"]  # 180 mm square
BIG = Printer("a 400 mm test printer", (400.0, 400.0, 400.0))


def test_a_finger_run_too_long_for_the_printer_is_built_in_pieces_that_fit(tmp_path: Path) -> None:
    design = long_finger(9)  # 278 mm after the joint
    result = build(design, tmp_path, printer=MINI, title="long finger", flange=None)
    assert result.problems == []
    names = [p.name for p in result.parts.parts]
    assert "segment-j3" not in names and {"segment-j3-1", "segment-j3-2"} <= set(names)
    assert not (tmp_path / "parts" / "segment-j3.stl").exists()
    (split,) = result.splits
    assert split.part == "segment-j3" and len(split.pins) == 2 * len(split.faces)
    volume = np.array(MINI.build_volume)
    for piece in split.pieces:
        report = next(r for r in result.reports if r.name == piece.name)
        assert report.problems == [] and report.bodies == 1 and report.watertight
        assert report.orientation is not None
        mesh = trimesh.load_mesh(tmp_path / "parts" / f"{piece.name}.stl")
        assert mesh.is_watertight and max(mesh.extents) < 1.5 * max(volume)
    # The pieces are cut between solid segments only, never through the joint or the adapter.
    for a, b, cell_a, cell_b in split.faces:
        assert cell_a.startswith("s") and cell_b.startswith("s"), (a, b, cell_a, cell_b)
    # The joint keeps the range the whole run allowed, and its tongue is in the first piece.
    whole = build(long_finger(9), tmp_path / "whole", printer=BIG, flange=None)
    assert whole.splits == () and result.free_ranges == whole.free_ranges
    assert "j3" in split.pieces[0].nodes
    steps = (tmp_path / "assembly.md").read_text()
    assert "Join palm and segment-j3-1 at j3" in steps
    assert "at the face where" in steps and "bushing hole" not in steps.split("at the face")[1]


def test_the_pins_of_a_cut_finger_clear_its_channels_and_line_up(tmp_path: Path) -> None:
    """Each pin's hole is in both pieces (the pin, set in, touches no piece's material) and no
    pin's hole opens into a cable channel: the pieces are still watertight with one body, and a
    pin overlaps neither piece."""
    result = build(long_finger(9), tmp_path, printer=MINI, flange=None)
    (split,) = result.splits
    pieces = {p.name: p.mesh() for p in split.pieces}
    for pin in split.pins:
        pin_mesh = trimesh.Trimesh(*_mesh_arrays(pin.solid))
        for name in pin.between:
            inside = pieces[name].contains(pin_mesh.vertices)
            assert inside.mean() < 0.05, (name, inside.mean())  # a hole round the pin
        ends = [pin.centre - pin.axis * 7.5, pin.centre + pin.axis * 7.5]
        for name, end in zip(pin.between, ends, strict=True):
            # Beside the pin's hole, a millimetre out, there is material all round it.
            around = end + np.array([[0, 0, 2.6], [0, 0, -2.6], [0, 2.6, 0], [0, -2.6, 0]])
            assert pieces[name].contains(around).all(), (name, pin.centre)


def test_a_finger_run_that_fits_is_not_split_and_short_runs_have_no_units(tmp_path: Path) -> None:
    result = build(long_finger(2), tmp_path, printer=MINI, flange=None)
    assert result.splits == () and "segment-j3" in [p.name for p in result.parts.parts]
    assembly = assemble(long_finger(1))
    body = next(b for b in assembly.bodies if b.name == "segment-j3")
    assert shaft_units(assembly, body) == {}  # an adapter and one solid: nothing to cut between
    assembly = assemble(long_finger(3))
    body = next(b for b in assembly.bodies if b.name == "segment-j3")
    units = shaft_units(assembly, body)
    name = {i: p.name for i, p in assembly.placed.items()}
    names = {name[k]: [name[n] for n in v] for k, v in units.items()}
    assert names == {"s5": ["s5", "j3", "a4"], "s6": ["s6"], "s7": ["s7"]}
    parts = print_parts(assembly).parts
    assert [p.name for p in parts] == ["palm", "segment-j3"]


def _mesh_arrays(solid: object) -> tuple[np.ndarray, np.ndarray]:
    from handloom.parts.print_parts import to_trimesh

    mesh = to_trimesh(solid)  # type: ignore[arg-type]
    return mesh.vertices, mesh.faces
