"""handloom build: the fabrication package of the four paper hands, and the checks behind it."""

from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import trimesh

from geometry_helpers import checked_paper_hand
from handloom.grammar.derivation import derive
from handloom.make.build import IncompleteDesign, build
from handloom.paper.hands import PAPER_HANDS
from handloom.parts import solids
from handloom.parts.checks import check_part, intersections, lay_flat, wall_thickness
from handloom.parts.dimensions import DIMENSIONS, PRINTERS

HANDS = list(PAPER_HANDS)


@pytest.mark.parametrize("hand", HANDS)
def test_every_part_of_the_paper_hands_is_printable(hand: str) -> None:
    checked = checked_paper_hand(hand)
    assert checked.problems() == []
    for report in checked.reports:
        assert report.min_wall >= DIMENSIONS.min_wall
        assert report.orientation is not None


@pytest.mark.parametrize("hand", HANDS)
def test_building_a_paper_hand_writes_the_whole_package(hand: str, tmp_path: Path) -> None:
    design = PAPER_HANDS[hand].design()
    result = build(design, tmp_path, title=hand, pictures=(hand == "egg"))
    assert result.problems == []
    assert result.box is not None
    hand_names = [p.name for p in result.parts.parts]
    box_names = [p.name for p in result.box.parts]
    names = hand_names + box_names
    assert sorted(p.stem for p in (tmp_path / "parts").glob("*.stl")) == sorted(names)
    volume = np.array(PRINTERS["markforged-mark-two"].build_volume)
    for name in names:
        mesh = trimesh.load_mesh(tmp_path / "parts" / f"{name}.stl")
        assert mesh.is_watertight and mesh.is_volume
        assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-6), "laid on the bed"
        assert np.all(mesh.extents <= volume + 1e-6), "within the printer"
    scene = trimesh.load(tmp_path / "hand.glb")
    assert ("motor-box" in "".join(scene.geometry) and "servo" in "".join(scene.geometry)) or (
        not result.box.layout.motors
    )
    drawn = len(hand_names) + len(result.parts.pins) + len(box_names)
    drawn += len(result.box.servos) + len(result.box.cables) + len(result.box.pins)
    assert len(scene.geometry) == drawn
    rows = list(csv.DictReader((tmp_path / "bom.csv").open()))
    kinds = [r["kind"] for r in rows]
    assert sum(int(r["quantity"]) for r in rows if r["kind"] == "printed") == len(names)
    driven = [j for j in design.joints() if j.driven]
    motors = [r for r in rows if r["kind"] == "motor"]
    assert (int(motors[0]["quantity"]) if motors else 0) == len(driven)
    assert kinds.count("cable") == len(driven)
    screws = {r["item"]: int(r["quantity"]) for r in rows if r["kind"] == "screw"}
    assert screws["socket head screw ISO 4762 M3 × 12"] == 4  # palm to box
    assert screws["socket head screw ISO 4762 M6 × 14"] == 4  # box to the UR5's flange
    if driven:
        assert screws["socket head screw ISO 4762 M3 × 10"] == 2 * len(driven)  # the straps
    for row in rows:
        if row["kind"] == "printed":
            assert float(row["mass_g"]) == pytest.approx(
                float(row["volume_mm3"]) * 1.2e-3, rel=1e-3
            )
        if row["kind"] == "cable":
            assert float(row["length_mm"]) > 2 * DIMENSIONS.motor_spool_offset
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["problems"] == [] and len(report["parts"]) == len(names)
    servos = [m["joint"] for m in report["motor_box"]["motors"]]
    assert servos == [j.node for j in result.assembly.joints if j.driven]
    sheet = (tmp_path / "assembly.md").read_text()
    assert sheet.startswith(f"# Assembly sheet: {hand}")
    for name in names:
        assert f"parts/{name}.stl" in sheet
    assert "Mount the box on the arm" in sheet


def test_the_assembly_sheet_pictures_exist_and_show_something(tmp_path: Path) -> None:
    from PIL import Image

    result = build(PAPER_HANDS["egg"].design(), tmp_path, title="egg")
    assert result.box is not None
    sheet = (tmp_path / "assembly.md").read_text()
    pictures = [
        line.split("(")[1].rstrip(")") for line in sheet.splitlines() if line.startswith("![")
    ]
    # The hand, its 7 parts and the motor box's parts; the box's own picture is in its step.
    assert "images/hand.png" in pictures and len(pictures) == 1 + 7 + len(result.box.parts)
    assert "images/motor-box.png" in sheet
    pictures.append("images/motor-box.png")
    for picture in pictures:
        pixels = np.asarray(Image.open(tmp_path / picture).convert("L"), dtype=float)
        assert pixels.std() > 10, f"{picture} is blank"
        assert (pixels < 250).mean() > 0.02, f"{picture} shows almost nothing"


def test_an_incomplete_design_is_refused_with_what_is_open(tmp_path: Path) -> None:
    egg = PAPER_HANDS["egg"].design()
    partial = derive(egg.grammar, egg.steps[:12])
    with pytest.raises(IncompleteDesign, match=r"3 non-terminal\(s\) left: F6, Q8, P"):
        build(partial, tmp_path)
    assert not (tmp_path / "parts").exists()


def test_a_rebuild_removes_parts_that_no_longer_exist(tmp_path: Path) -> None:
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "segment-j99.stl").write_text("stale")
    (tmp_path / "parts" / "notes.txt").write_text("mine")
    build(PAPER_HANDS["wing_screw"].design(), tmp_path, pictures=False)
    names = sorted(p.name for p in (tmp_path / "parts").iterdir())
    assert names == ["motor-box.stl", "notes.txt", "palm.stl"]


# -- the checks themselves: each one fails where it must ----------------------------------------


def test_a_thin_wall_fails_the_wall_check() -> None:
    plate = solids.box((0, 0, 0), (30, 30, 0.5))
    mesh = trimesh.Trimesh(*_arrays(plate))
    assert wall_thickness(mesh) == pytest.approx(0.5, abs=1e-6)
    report = check_part("plate", plate, mesh, PRINTERS["markforged-mark-two"])
    assert any("thin" in p for p in report.problems)


def test_a_part_checked_again_has_the_same_report_of_its_own() -> None:
    """Reports are kept by the part's name, printer and bytes: the same part checks the same
    (a copy, its transform an array of its own); another name or printer is checked anew."""
    bar = solids.box((0, 0, 0), (40, 10, 5))
    mesh = trimesh.Trimesh(*_arrays(bar))
    mark_two, mini = PRINTERS["markforged-mark-two"], PRINTERS["prusa-mini"]
    first = check_part("bar", bar, mesh, mark_two)
    again = check_part("bar", bar, mesh, mark_two)
    assert replace(again, orientation=None) == replace(first, orientation=None)
    assert again.orientation is not None and first.orientation is not None
    assert again.orientation.size == first.orientation.size
    assert again.orientation.transform is not first.orientation.transform
    assert np.array_equal(again.orientation.transform, first.orientation.transform)
    assert check_part("other bar", bar, mesh, mark_two).name == "other bar"
    assert check_part("bar", bar, mesh, mini).problems == []


def test_a_surface_that_touches_itself_along_an_edge_is_not_a_closed_2_manifold() -> None:
    """Two cubes that share one edge, alone or joined by a slab over both into one body: the
    solid's own mesh keeps that edge's vertices apart (closed), but the STL a slicer reads joins
    them, and there the edge is shared by four faces. A cube beside it passes."""
    printer = PRINTERS["markforged-mark-two"]
    cubes = solids.union(
        [solids.box((0, 0, 0), (10, 10, 10)), solids.box((10, 10, 0), (20, 20, 10))]
    )
    bridged = solids.union([cubes, solids.box((0, 0, 10), (20, 20, 15))])
    for solid, bodies in ((cubes, 2), (bridged, 1)):
        mesh = trimesh.Trimesh(*_arrays(solid), process=False)
        assert mesh.is_watertight  # as the solid holds it: why the check passed such a part
        report = check_part("touching", solid, mesh, printer)
        assert not report.watertight and not report.is_volume
        assert report.shared_edges >= 1 and report.open_edges == 0
        assert report.bodies == bodies
        assert any(
            p.startswith("not watertight: not a closed 2-manifold as its STL holds it (")
            and "shared by more than two faces" in p
            for p in report.problems
        ), report.problems
    cube = solids.box((0, 0, 0), (10, 10, 10))
    sound = check_part("cube", cube, trimesh.Trimesh(*_arrays(cube), process=False), printer)
    assert sound.watertight and sound.winding_consistent and sound.is_volume
    assert sound.problems == [] and sound.shared_edges == sound.open_edges == 0


def test_a_channel_with_a_sound_wall_passes_but_a_thin_lid_does_not() -> None:
    block = solids.box((0, 0, 0), (20, 20, 10))
    channel = solids.subtract(block, [solids.cylinder((5, -1, 2.1), (5, 21, 2.1), 0.9)])
    assert wall_thickness(trimesh.Trimesh(*_arrays(channel))) == pytest.approx(1.2, abs=0.05)
    web = solids.subtract(block, [solids.box((2, 2, 2), (18, 18, 9.6))])  # a 0.4 mm lid
    assert wall_thickness(trimesh.Trimesh(*_arrays(web))) < DIMENSIONS.min_wall


def test_a_part_larger_than_the_printer_does_not_fit_but_turns_to_fit_when_it_can() -> None:
    printer = PRINTERS["markforged-mark-two"]
    too_big = trimesh.creation.box((400, 50, 50))
    assert lay_flat(too_big, printer) is None
    diagonal = trimesh.creation.box((300, 20, 10))
    diagonal.apply_transform(trimesh.transformations.rotation_matrix(0.7, [0, 0, 1]))
    fit = lay_flat(diagonal, printer)
    assert fit is not None and fit.size[0] == pytest.approx(300, abs=1e-6)


def test_two_parts_in_one_place_overlap() -> None:
    a = solids.box((0, 0, 0), (10, 10, 10))
    b = solids.box((5, 5, 5), (15, 15, 15))
    c = solids.box((10, 0, 0), (20, 10, 10))  # touches a only
    assert intersections({"a": a, "b": b, "c": c}) == [
        ("a", "b", pytest.approx(125.0)),
        ("b", "c", pytest.approx(125.0)),
    ]


def _arrays(solid: object) -> tuple[np.ndarray, np.ndarray]:
    mesh = solid.to_mesh()  # type: ignore[attr-defined]
    return np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts)


def test_identical_parts_are_counted_and_mirror_images_are_not(tmp_path: Path) -> None:
    build(PAPER_HANDS["egg"].design(), tmp_path, pictures=False)
    rows = {
        r["item"]: r
        for r in csv.DictReader((tmp_path / "bom.csv").open())
        if r["kind"] == "printed"
    }
    # The two forks are mirror images (their inner fingers' joints turn 90° and 270°, to pinch
    # the egg), and so are the inner fingers: a row each.
    for item in ("segment-k3", "segment-k5", "segment-j10", "segment-j14"):
        assert rows[item]["quantity"] == "1", item
    # The knuckles' straps are one shape: one row, counted.
    assert int(rows["strap-k3"]["quantity"]) > 1 and "one shape for" in rows["strap-k3"]["notes"]


def test_same_shape_is_up_to_rotation_not_reflection() -> None:
    from handloom.make.identical_parts import same_shape

    base = trimesh.creation.box((30, 10, 5))
    notch = trimesh.creation.box((4, 4, 6))
    notch.apply_translation((11, 3, 0))
    part = trimesh.boolean.difference([base, notch], engine="manifold")
    turned = part.copy()
    turned.apply_transform(trimesh.transformations.rotation_matrix(1.1, [0.3, 0.5, 0.8]))
    turned.apply_translation((40, -7, 3))
    mirrored = part.copy()
    mirrored.apply_transform(np.diag([-1.0, 1.0, 1.0, 1.0]))
    mirrored.invert()
    mirrored.apply_transform(trimesh.transformations.rotation_matrix(0.4, [0, 0, 1]))
    assert same_shape(part, turned)
    assert not same_shape(part, mirrored)


def test_joints_report_how_far_they_really_turn() -> None:
    from handloom.parts.assembly import assemble
    from handloom.parts.joint_ranges import free_ranges
    from handloom.parts.print_parts import print_parts

    egg = assemble(PAPER_HANDS["egg"].design())
    ranges = free_ranges(egg, print_parts(egg))
    # The outer fingers flex their whole range: a pin's square ends clear the plates and the bar.
    for joint in ("j7", "j17"):
        assert ranges[joint] == (0.0, 90.0)
    # The inner two, turned to sweep toward each other in the palm's plane, stop part-way.
    for joint in ("j10", "j14"):
        low, high = ranges[joint]
        assert low == 0.0 and 5 < high < 60
    # The two forked fingers hit each other when their knuckles turn toward each other.
    low, high = ranges["k3"]
    assert -30 < low < -1 and high == 30.0
    low, high = ranges["k5"]
    assert low == -30.0 and 1 < high < 30


def test_a_part_that_fits_only_on_its_side_says_so(tmp_path: Path) -> None:
    # The scissors hand as it was before its fingers stood side by side: its palm, 3 × 2 cells
    # with knuckles on three sides, fits the Mark Two's bed only stood on a smaller face.
    from handloom.design_file import load_design

    sideways, _ = load_design(Path(__file__).parent / "data" / "palm-fits-on-its-side.json")
    result = build(sideways, tmp_path, pictures=False)
    palm = next(r for r in result.reports if r.name == "palm")
    assert palm.orientation is not None and not palm.orientation.on_largest_face
    assert "stood on a smaller face" in (tmp_path / "bom.csv").read_text()
    assert any(
        "k3" in w
        for w in build(PAPER_HANDS["egg"].design(), tmp_path / "egg", pictures=False).warnings
    )
