"""A palm too large for the printer is built in pieces that fit, cut where its cells meet and
joined by glued dowel pins; one that cannot be cut small enough is refused, naming the part and
the printer."""

from __future__ import annotations

import csv
import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from handloom.cli import app
from handloom.design_file import save_design
from handloom.grammar.derivation import derive
from handloom.grammar.design import Design, Step
from handloom.grammar.rules import reference_grammar
from handloom.make.build import build
from handloom.make.slicer import find_slicer
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.checks import check_part
from handloom.parts.dimensions import DIMENSIONS as D
from handloom.parts.dimensions import PRINTERS, Printer


def s(rule: str, at: str, **options: str | int) -> Step:
    return Step(rule=rule, at=at, **options)  # type: ignore[arg-type]


@cache
def long_palm() -> Design:
    """A palm five cells long with a knuckle and finger at its end, a thumb knuckle on the third
    cell and a connector beside the wrist: 259 mm long, too long for a 180 mm printer."""
    steps = [
        s("Rp1", "W0", side="up"),
        s("Rp5", "C1", side="up"),
        s("Rp5", "C2", side="up"),
        s("Rp5", "C3", side="up"),
        s("Rp6", "C4", side="up"),
        s("Rp4", "C2", side="left"),
        s("Rp1", "W0", side="right"),
        *(s("Rp7", c) for c in ("C1", "C2", "C3", "C4", "C7")),
        s("Rf3", "n5"),
        s("Rf8", "B8", turn=0),
        s("Rf12", "Q9"),
        s("Rf3", "k6"),
        s("Rf8", "B11", turn=0),
        s("Rf12", "Q12"),
        s("Rf2", "P"),
    ]
    return derive(reference_grammar(), steps)


MINI = PRINTERS["prusa-mini"]
SMALL = Printer("a 70 mm test printer", (70.0, 70.0, 70.0))  # cuts x and knuckle faces too


def test_the_long_palm_does_not_fit_the_prusa_mini_whole(tmp_path: Path) -> None:
    """The premise: unsplit, the palm is refused by the printer-fit check."""
    from handloom.parts.assembly import assemble
    from handloom.parts.print_parts import print_parts

    palm = print_parts(assemble(long_palm())).parts[0]
    report = check_part(palm.name, palm.solid, palm.mesh(), MINI)
    assert palm.name == "palm" and report.orientation is None


def test_a_palm_too_large_for_the_printer_is_built_in_pieces_that_fit(tmp_path: Path) -> None:
    result = build(long_palm(), tmp_path, printer=MINI, title="long palm", flange=None)
    assert result.problems == []
    names = [p.name for p in result.parts.parts]
    assert "palm" not in names and names[:2] == ["palm-1", "palm-2"]  # fewest: two
    assert not (tmp_path / "parts" / "palm.stl").exists()
    volume = np.array(MINI.build_volume)
    for report in result.reports:
        assert report.problems == [] and report.bodies == 1
    for name in ("palm-1", "palm-2"):
        mesh = trimesh.load_mesh(tmp_path / "parts" / f"{name}.stl")
        assert mesh.is_watertight and mesh.is_volume
        assert np.all(mesh.extents <= volume + 1e-6) and mesh.bounds[0][2] == pytest.approx(0)
    # The pieces are the palm: together they hold every component it held, each once.
    pieces = result.splits[0].pieces
    assert sorted(n for p in pieces for n in p.nodes) == sorted(
        ["w0", "c1", "c2", "c3", "c4", "n5", "j8", "k6", "c7"]
    )

    rows = list(csv.DictReader((tmp_path / "bom.csv").open()))
    pins = [r for r in rows if r["item"] == "dowel pin ISO 2338 3 m6 × 16 mm, steel"]
    faces = result.splits[0].faces
    assert len(pins) == 1 and int(pins[0]["quantity"]) == 2 * len(faces) == 2
    assert any(r["kind"] == "adhesive" and int(r["quantity"]) == 1 for r in rows)
    assert sum(int(r["quantity"]) for r in rows if r["kind"] == "printed") == len(names)

    report = json.loads((tmp_path / "report.json").read_text())
    (split,) = report["splits"]
    assert split["part"] == "palm" and [p["name"] for p in split["pieces"]] == names[:2]
    assert [f["pieces"] for f in split["faces"]] == [["palm-1", "palm-2"]]
    assert len(split["faces"][0]["pins"]) == 2
    joints = {j["node"]: j["parent"] for j in report["joints"]}
    assert joints["j8"] == "palm-2" and joints["k6"] == "palm-1"

    sheet = (tmp_path / "assembly.md").read_text()
    assert "Join palm-1 and palm-2" in sheet and "images/split-palm.png" in sheet
    assert (tmp_path / "images" / "split-palm.png").stat().st_size > 1000
    scene = trimesh.load(tmp_path / "hand.glb")
    assert len(scene.geometry) == len(names) + len(result.parts.pins) + 2


def _inside(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    return np.asarray(mesh.contains(points))


def test_the_pin_holes_line_up_across_every_cut_face(tmp_path: Path) -> None:
    result = build(long_palm(), tmp_path, printer=SMALL, pictures=False, flange=None)
    assert result.problems == []
    (split,) = result.splits
    pieces = {p.name: p.mesh() for p in split.pieces}
    assert len(pieces) > 4
    assert len({tuple(np.round(np.abs(p.axis), 6)) for p in split.pins}) == 2, "x and y faces"
    cells = {c for _, _, a, b in split.faces for c in (a, b)}
    assert "n5" in cells and "w0" in cells  # a knuckle face and a wrist face are cut
    hole = D.split_pin_hole_diameter / 2
    half = D.split_pin_length / 2
    for pin in split.pins:
        across = np.cross([0.0, 0.0, 1.0], pin.axis)
        up = np.cross(pin.axis, across)
        for name, sign in ((pin.between[0], -1.0), (pin.between[1], 1.0)):
            mesh = pieces[name]
            depths = np.linspace(0.3, half, 6)
            axis_points = pin.centre + sign * depths[:, None] * pin.axis
            assert not _inside(mesh, axis_points).any(), f"{name}: no hole along the pin"
            angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
            around = np.array(
                [
                    p + (hole + 0.5) * (np.cos(t) * across + np.sin(t) * up)
                    for p in axis_points[1:]
                    for t in angles
                ]
            )
            assert _inside(mesh, around).all(), f"{name}: the hole is not in solid material"
            bottom = pin.centre + sign * (half + D.split_pin_hole_extra + 0.4) * pin.axis
            assert _inside(mesh, bottom[None, :]).all(), f"{name}: the hole is not blind"


def test_a_cell_too_large_alone_is_refused_naming_the_part_and_the_printer(
    tmp_path: Path,
) -> None:
    tiny = Printer("Tiny Test Printer", (50.0, 50.0, 50.0))
    result = build(long_palm(), tmp_path, printer=tiny, pictures=False, flange=None)
    assert result.splits == ()
    problems = [p for p in result.problems if "cannot be split" in p]
    assert len(problems) == 1
    assert "part palm" in problems[0] and "Tiny Test Printer (50 × 50 × 50 mm)" in problems[0]
    assert "cell n5 (with j8) alone does not fit" in problems[0]
    assert (tmp_path / "parts" / "palm.stl").exists()


def test_a_palm_that_fits_is_not_split(tmp_path: Path) -> None:
    result = build(
        PAPER_HANDS["scissors"].design(), tmp_path, printer=MINI, pictures=False, flange=None
    )
    assert result.problems == [] and result.splits == ()
    assert "palm" in [p.name for p in result.parts.parts]
    assert "splits" not in json.loads((tmp_path / "report.json").read_text())
    assert "adhesive" not in (tmp_path / "bom.csv").read_text()


@pytest.mark.skipif(find_slicer() is None, reason="PrusaSlicer is not installed")
def test_the_pieces_of_a_split_palm_slice(tmp_path: Path) -> None:
    design_path = tmp_path / "long_palm.json"
    save_design(design_path, long_palm())
    out = tmp_path / "build"
    result = CliRunner().invoke(
        app,
        ["build", str(design_path), "-o", str(out), "--printer", "prusa-mini", "--slice",
         "--no-pictures"],
        catch_exceptions=False,
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    rows = {r["item"]: r for r in csv.DictReader((out / "bom.csv").open())}
    for piece in ("palm-1", "palm-2"):
        assert (out / "gcode" / f"{piece}.gcode").exists()
        assert float(rows[piece]["print_time_min"]) > 10
        assert "mass from the slicer" in rows[piece]["notes"]


def test_a_shaped_palm_is_cut_at_rest_and_its_pieces_follow_the_shape(tmp_path: Path) -> None:
    from handloom.parts.assembly import assemble
    from handloom.shape.control_points import rest_shape
    from handloom.shape.edits import Edit, apply_edit

    assembly = assemble(long_palm())
    shape = apply_edit(assembly, rest_shape(assembly), Edit("widen", part="n5", by=1.3))
    result = build(long_palm(), tmp_path, printer=MINI, pictures=False, shape=shape, flange=None)
    assert result.problems == []
    sizes = {r.name: r.orientation.size for r in result.reports if r.orientation}
    # palm-2 holds the widened knuckle: 40 mm across at rest, wider now, and still it fits.
    assert [p.name for p in result.splits[0].pieces] == ["palm-1", "palm-2"]
    assert sizes["palm-2"][1] > 45 and max(sizes["palm-2"]) <= 180


def _grid(columns: int, rows: int):
    """Blocks of one unit each on a grid, and the faces between grid neighbours."""
    from handloom.parts.split_faces import CutFace

    blocks = [frozenset([r * columns + c]) for r in range(rows) for c in range(columns)]
    faces = []
    for r in range(rows):
        for c in range(columns):
            here = r * columns + c
            for other in ([here + 1] if c + 1 < columns else []) + (
                [here + columns] if r + 1 < rows else []
            ):
                faces.append(CutFace(here, other, np.zeros(3), np.array([1.0, 0, 0]), ()))
    return blocks, faces


def _connected(group: frozenset[int], columns: int) -> bool:
    seen, stack = set(), [min(group)]
    while stack:
        u = stack.pop()
        seen.add(u)
        c = u % columns
        for v in (u - 1 if c else -1, u + 1 if c + 1 < columns else -1, u - columns, u + columns):
            if v in group and v not in seen:
                stack.append(v)
    return seen == set(group)


def test_the_fewest_pieces_are_found_exactly_for_a_small_palm_and_greedily_for_a_huge_one() -> None:
    """A palm the grammar grows to 25 cells has millions of connected groups: the exact search
    stops at its budget and the pieces are grown greedily, each connected and fitting, in well
    under a second; a small palm still gets the fewest pieces."""
    import time

    from handloom.parts.palm_split import _fewest_pieces

    def fits(units: frozenset[int]) -> bool:
        return len(units) <= 4

    blocks, faces = _grid(3, 2)
    exact = _fewest_pieces(blocks, faces, fits)
    assert exact is not None and len(exact) == 2  # 6 cells, 4 to a piece: two
    blocks, faces = _grid(5, 5)
    start = time.monotonic()
    grown = _fewest_pieces(blocks, faces, fits)
    assert time.monotonic() - start < 10.0  # the exact search would not end today
    assert grown is not None
    assert sorted(u for g in grown for u in g) == list(range(25))  # every cell once
    assert all(fits(g) and _connected(g, 5) for g in grown)
    assert len(grown) <= 9  # 25 cells, 4 a piece: at least 7; greedy stays near
