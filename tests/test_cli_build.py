"""handloom build / model / apply's collision check, driven as a user would."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from cli_helpers import run
from conftest import ROOT
from handloom.make.slicer import SlicerError, find_slicer, parse_gcode_estimates


def test_build_writes_the_package_and_reports_progress(tmp_path: Path) -> None:
    out = tmp_path / "egg"
    output = run("build", ROOT / "examples" / "egg.json", "-o", out)
    assert "7 parts, 6 pins, 6 motors" in output
    assert "checking parts" in output and "rendering pictures" in output  # progress on stderr
    for name in ("hand.glb", "bom.csv", "assembly.md", "report.json", "images/hand.png"):
        assert (out / name).exists(), name
    # 7 hand parts; the motor box in two halves, a strap and a spool per servo.
    assert "motor box: 14 parts" in output
    assert len(list((out / "parts").glob("*.stl"))) == 7 + 2 + 2 * 6
    # the hand in simulation: drawn at rest and closed, and in the sheet with each motor's turn
    assert "sim/hand.png  sim/closed.png" in output
    rest, closed = (
        np.asarray(Image.open(out / "sim" / n).convert("RGB"), dtype=float)
        for n in ("hand.png", "closed.png")
    )
    assert rest.shape == closed.shape == (480, 640, 3)
    assert np.abs(rest - closed).mean() > 2  # the fingers moved
    sheet = (out / "assembly.md").read_text()
    section = sheet[sheet.index("## In simulation") :]
    assert "](sim/hand.png)" in section and "](sim/closed.png)" in section
    rows = [r for r in section.splitlines() if r.startswith("| j") or r.startswith("| k")]
    assert len(rows) == 6  # a row a motor
    assert all(r.split("|")[2].strip() in ("flexor", "extensor", "positive", "negative")
               for r in rows)  # fmt: skip


def test_build_json_and_no_pictures(tmp_path: Path) -> None:
    output = run(
        "build", ROOT / "examples" / "wing_screw.json", "-o", tmp_path, "--json", "--no-pictures"
    )
    report = json.loads(output)
    assert report["problems"] == [] and [p["name"] for p in report["parts"]] == [
        "palm",
        "motor-box",
    ]
    assert not (tmp_path / "images").exists()


def test_build_flange_option_and_no_motor_box(tmp_path: Path) -> None:
    design = ROOT / "examples" / "wing_screw.json"
    run("build", design, "-o", tmp_path / "plate", "--flange", "plate", "--no-pictures", "--no-sim")
    report = json.loads((tmp_path / "plate" / "report.json").read_text())
    assert report["motor_box"]["flange"] == "plate"
    rows = list(csv.DictReader((tmp_path / "plate" / "bom.csv").open()))
    assert any(r["item"] == "socket head screw ISO 4762 M6 × 14" for r in rows)
    assert not any(r["item"].startswith("dowel pin ISO 2338 6") for r in rows)  # no pin hole
    run("build", design, "-o", tmp_path / "none", "--flange", "none", "--no-pictures", "--no-sim")
    assert not (tmp_path / "none" / "parts" / "motor-box.stl").exists()
    assert "motor_box" not in json.loads((tmp_path / "none" / "report.json").read_text())
    output = run("build", design, "-o", tmp_path / "x", "--flange", "kuka", code=1)
    assert "unknown flange 'kuka'" in output and "iso-9409-1-50-4-M6" in output


def test_build_refuses_an_incomplete_design(tmp_path: Path) -> None:
    design = tmp_path / "d.json"
    run("new", design)
    run("apply", design, "Rp1", "--at", "W0", "--side", "up")
    output = run("build", design, "-o", tmp_path / "out", code=1)
    assert "not complete" in output and "W0, C1, P" in output
    assert not (tmp_path / "out").exists()


def test_build_names_an_unknown_printer(tmp_path: Path) -> None:
    output = run(
        "build", ROOT / "examples" / "egg.json", "-o", tmp_path, "--printer", "mk9", code=1
    )
    assert "unknown printer 'mk9'" in output and "markforged-mark-two" in output


def test_model_writes_a_partial_design_in_green_and_yellow(tmp_path: Path) -> None:
    design = tmp_path / "d.json"
    run("new", design)
    run("apply", design, "Rp2", "--at", "W0", "--side", "up")
    run("apply", design, "Rf3", "--at", "k1")
    output = run("model", design, "-o", tmp_path / "hand.glb", "--png", tmp_path / "hand.png")
    assert "3 components (partial: B2, P open)" in output
    scene = trimesh.load(tmp_path / "hand.glb")
    colours = {tuple(g.visual.main_color[:3]) for g in scene.geometry.values()}
    assert len(colours) >= 2  # terminal yellow, non-terminal green (and grey pins)
    assert (tmp_path / "hand.png").stat().st_size > 1000


def test_apply_refuses_a_part_that_would_collide_and_keeps_the_file(tmp_path: Path) -> None:
    design = tmp_path / "d.json"
    run("new", design)
    # Two knuckles side by side, both facing up: a three-branch fork on one leaves no room
    # for the other's finger.
    for args in (
        ("Rp1", "--at", "W0", "--side", "up"),
        ("Rp5", "--at", "C1", "--side", "right"),
        ("Rp4", "--at", "C1", "--side", "up"),
        ("Rp4", "--at", "C2", "--side", "up"),
        ("Rp7", "--at", "C1"),
        ("Rp7", "--at", "C2"),
        ("Rf3", "--at", "k3"),
        ("Rf9", "--at", "B5", "--branches", "3"),
    ):
        run("apply", design, *args)
    before = design.read_bytes()
    output = run("apply", design, "Rf3", "--at", "k4", code=1)
    assert "F5 would overlap B6 by" in output and "the design is unchanged" in output
    assert design.read_bytes() == before


def test_gcode_estimates_are_read_from_the_footer() -> None:
    footer = (
        "G1 X1 Y1\n; filament used [mm] = 1234.56\n; filament used [g] = 3.71\n"
        "; estimated printing time (normal mode) = 1h 2m 30s\n"
    )
    estimate = parse_gcode_estimates(footer)
    assert estimate.minutes == pytest.approx(62.5)
    assert estimate.filament_g == pytest.approx(3.71) and estimate.filament_mm == pytest.approx(
        1234.56
    )
    default_profile = "; filament used [cm3] = 10.00\n; total filament used [g] = 0.00\n"
    no_density = parse_gcode_estimates(
        default_profile + "; estimated printing time (normal mode) = 5m\n"
    )
    assert no_density.filament_g == pytest.approx(12.0) and no_density.minutes == 5
    with pytest.raises(SlicerError, match="no '; estimated printing time"):
        parse_gcode_estimates("G1 X0\n")


@pytest.mark.skipif(find_slicer() is None, reason="PrusaSlicer is not installed")
def test_build_slice_adds_print_time_and_material(tmp_path: Path) -> None:
    run("build", ROOT / "examples" / "wing_screw.json", "-o", tmp_path, "--slice", "--no-pictures")
    rows = list(csv.DictReader((tmp_path / "bom.csv").open()))
    palm = next(r for r in rows if r["item"] == "palm")
    assert float(palm["print_time_min"]) > 10 and float(palm["mass_g"]) > 10
    assert "mass from the slicer" in palm["notes"]
    assert (tmp_path / "gcode" / "palm.gcode").exists()


def test_random_designs_from_the_cli_do_not_collide(tmp_path: Path) -> None:
    from handloom.design_file import load_design
    from handloom.parts.assembly import assemble
    from handloom.parts.collisions import cage_collisions

    for seed in (1, 3):
        path = tmp_path / f"r{seed}.json"
        run("random", "-o", path, "--seed", str(seed), "--size", "40")
        design, _ = load_design(path)
        assert cage_collisions(assemble(design)) == []


def test_build_into_a_file_fails_at_once(tmp_path: Path) -> None:
    target = tmp_path / "file"
    target.write_text("x")
    output = run("build", ROOT / "examples" / "egg.json", "-o", target, code=1)
    assert "exists and is not a folder" in output


def test_report_json_names_turned_joints_as_the_design_does(tmp_path: Path) -> None:
    run("build", ROOT / "examples" / "scissors.json", "-o", tmp_path, "--no-pictures")
    joints = {j["node"]: j for j in json.loads((tmp_path / "report.json").read_text())["joints"]}
    assert joints["j16"]["type"] == "pin ab/adduction" and joints["j18"]["type"] == "pin flexion"


def test_model_can_show_the_cage_and_the_knitting_mesh(tmp_path: Path) -> None:
    run("model", ROOT / "examples" / "egg.json", "-o", tmp_path / "hand.glb", "--cage", "--knit")
    scene = trimesh.load(tmp_path / "hand.glb")
    assert {"cage", "knitting mesh"} <= set(scene.geometry)


def test_shape_edits_the_file_and_a_refused_edit_keeps_it(tmp_path: Path) -> None:
    design = tmp_path / "egg.json"
    run("example", "egg", "-o", design, "--rest")
    output = run("shape", design, "lengthen", "--finger", "1", "--by", "1.3")
    assert "lengthen: reshaped 7 component(s)" in output
    record = json.loads(design.read_text())
    assert set(record["shape"]["cage"]) >= {"f6", "j7", "t9"}
    assert record["shape"]["edits"] == [{"op": "lengthen", "finger": 1, "by": 1.3}]
    before = design.read_bytes()
    refused = run("shape", design, "widen", "--part", "a8", "--by", "0.5", code=1)
    assert "squeezed" in refused and "the design is unchanged" in refused
    assert design.read_bytes() == before
    # A rule-level command keeps the shape: lock and unlock a joint.
    run("lock", design, "j7")
    run("lock", design, "j7", "--unlock")
    assert json.loads(design.read_text())["shape"] == record["shape"]
    assert "lengthen finger 1 by 1.3" in run("shape", design, "show")
    points = run("shape", design, "show", "--part", "t9")
    assert "t9's cage" in points and len(points.strip().splitlines()) == 9
    run("build", design, "-o", tmp_path / "out", "--no-pictures")
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["problems"] == []
    run("shape", design, "reset")
    assert json.loads(design.read_text())["shape"] is None


def test_undo_and_apply_on_a_shaped_design_keep_a_file_that_loads(tmp_path: Path) -> None:
    shaped = tmp_path / "egg.json"
    shutil.copy(ROOT / "examples" / "egg.json", shaped)
    run("undo", shaped, "--steps", "3")
    assert "reshaped" in run("shape", shaped, "show")
    design = tmp_path / "o.json"
    run("example", "egg", "-o", design, "--rest")
    run("undo", design, "--steps", "16")
    run("shape", design, "lengthen", "--finger", "1", "--by", "1.3")
    run("apply", design, "Rf9", "--at", "B7", "--branches", "2")  # B7 becomes a fork: new cage
    assert "reshaped" in run("shape", design, "show")
    before = design.read_bytes()
    assert "finite" in run("shape", design, "shear", "--finger", "1", "--by", "nan", code=1)
    assert design.read_bytes() == before
