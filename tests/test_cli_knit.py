"""The sensors command and the knitting files a build writes, on the paper hands."""

from __future__ import annotations

import json
import shutil

import pytest

from conftest import ROOT
from handloom.design_file import load_design
from test_cli import run

EXAMPLES = ROOT / "examples"
PAPER_POINTS = {"egg": 24, "wing_screw": 9, "water_bottle": 18, "scissors": 6}


@pytest.mark.parametrize("name", list(PAPER_POINTS))
def test_the_paper_hands_carry_the_papers_sensors(name):
    _, record = load_design(EXAMPLES / f"{name}.json")
    assert record.sensors is not None
    assert sum(len(c.sensing) for c in record.sensors.covers) == PAPER_POINTS[name]


def test_build_writes_programs_patterns_and_the_sensor_map(tmp_path):
    out = tmp_path / "egg"
    printed = run("build", EXAMPLES / "egg.json", "-o", out, "--no-pictures")
    assert "4 sensor cover(s), 24 sensing points (run on the virtual machine)" in printed
    for cover in ("finger1", "finger2", "finger3", "finger4"):
        for layer in ("rows", "columns"):
            assert (out / "knit" / f"{cover}-{layer}.k").read_text().startswith(";!knitout-2")
            assert (out / "knit" / f"{cover}-{layer}.dat").stat().st_size > 0x600
        assert (out / "knit" / f"{cover}.svg").read_text().startswith("<svg")
    mapping = json.loads((out / "sensor_map.json").read_text())
    assert len(mapping["points"]) == 24
    pairs = {(p["row_channel"], p["column_channel"]) for p in mapping["points"]}
    assert len(pairs) == 24 and all(r < 32 and c < 32 for r, c in pairs)
    assert {p["finger"] for p in mapping["points"]} == {1, 2}  # two forked fingers, 4 tips
    assert all(p["asked"] and p["side"] == "palmar" for p in mapping["points"])
    report = json.loads((out / "report.json").read_text())
    assert [k["sensing_points"] for k in report["knitting"]] == [6, 6, 6, 6]
    assert all(k["virtual_machine"] for k in report["knitting"])
    bom = (out / "bom.csv").read_text()
    assert "sensor cover finger1,knitted,1" in bom


def test_sensors_commands_edit_the_file_and_refusals_change_nothing(tmp_path):
    path = tmp_path / "wing.json"
    shutil.copy(EXAMPLES / "wing_screw.json", path)
    run("sensors", path, "cover", "back", "--from", "s2", "--sides", "right,dorsal")
    run("sensors", path, "select", "back", "--grid", "2x2", "--side", "dorsal")
    run("sensors", path, "select", "back", "--stitch", "5,25", "--stitch", "9,25")
    _, record = load_design(path)
    back = record.sensors.covers[-1]
    assert back.name == "back" and back.sides == ("right", "dorsal") and len(back.sensing) == 6
    shown = run("sensors", path, "show", "back")
    assert "sensing points" in shown and "wired out" in shown
    before = path.read_bytes()
    for args, message in [
        (("select", "back", "--stitch", "5,2"), "no stitch at course 5, needle 2"),
        (("cover", "back", "--from", "s2"), "there is a cover back already"),
        (("cover", "x", "--from", "s2", "--sides", "left,right"), "not next to each other"),
        (("cover", "x", "--from", "s9"), "no node s9"),
        (("cover", "x", "--from", "s2", "--gauge", "fine"), "--gauge must be"),
        (("readout", "--rows", "2", "--columns", "2"), "the read-out has 2 × 2"),
        (("deselect", "back", "--stitch", "1,1"), "is not a sensing point"),
        (("remove", "nothing"), "there is no cover nothing"),
        (("twist", "back"), "unknown operation"),
    ]:
        printed = run("sensors", path, *args, code=1)
        assert message in " ".join(printed.split()), (args, printed)
        assert path.read_bytes() == before, args
    run("sensors", path, "select", "back", "--stitch", "5,25", "--toggle")
    _, record = load_design(path)
    assert (5, 25) not in record.sensors.covers[-1].sensing
    run("sensors", path, "deselect", "back", "--all")
    run("sensors", path, "remove", "back")
    _, record = load_design(path)
    assert [c.name for c in record.sensors.covers] == ["finger"]


def test_rule_and_shape_commands_keep_the_sensors(tmp_path):
    path = tmp_path / "egg.json"
    shutil.copy(EXAMPLES / "egg.json", path)
    run("lock", path, "k3")
    run("shape", path, "lengthen", "--part", "a8", "--by", "1.1")
    _, record = load_design(path)
    _, shipped = load_design(EXAMPLES / "egg.json")
    assert record.sensors == shipped.sensors
    shown = json.loads(run("sensors", path, "show", "--json"))
    assert len(shown["points"]) == 24


def test_show_writes_a_pattern_svg(tmp_path):
    svg = tmp_path / "thumb.svg"
    run("sensors", EXAMPLES / "scissors.json", "show", "thumb", "--svg", svg)
    text = svg.read_text()
    assert text.count("sensing point: row") == 6 and "<polygon" in text


def test_model_shows_the_covers_on_the_hand(tmp_path):
    import numpy as np
    import trimesh

    out = tmp_path / "egg.glb"
    run("model", EXAMPLES / "egg.json", "-o", out, "--covers")
    scene = trimesh.load(out)
    covers = {name: g for name, g in scene.geometry.items() if name.startswith("cover ")}
    assert set(covers) == {f"cover finger{i}" for i in range(1, 5)}
    from handloom.knit.cover_model import LIFT
    from handloom.make.hand_model import knitting_mesh
    from handloom.parts.assembly import assemble
    from handloom.shape.record import shape_from_record

    design, record = load_design(EXAMPLES / "egg.json")
    assembly = assemble(design)
    surface = knitting_mesh(assembly, shape_from_record(assembly, record.shape, "egg"))
    for mesh in covers.values():
        red = (mesh.visual.face_colors[:, :3] == (208, 0, 0)).all(axis=1)
        assert red.sum() >= 6, "sensing stitches are marked"
        _, distance, _ = trimesh.proximity.closest_point(surface, mesh.vertices[::7])
        assert np.abs(distance - LIFT).max() < 0.05, "the cover sits on the knitting mesh"


def test_review_cases_are_refused_clearly_and_change_nothing(tmp_path):
    path = tmp_path / "egg.json"
    shutil.copy(EXAMPLES / "egg.json", path)
    before = path.read_bytes()
    for args, message in [
        # two columns on edge needles the next course narrows: no column could hold them
        (("select", "finger1", "--stitch", "46,46", "--stitch", "46,47"), "on an edge the next"),
        (("cover", "t", "--from", "j7", "--sides", "palmar", "--gauge", "5x5"), "narrower than"),
        (("cover", "t", "--from", "j7", "--to", "a8"), "not a fingertip"),
        (("cover", "t", "--from", "c1"), "is a palm cell"),
        (("cover", "bad name", "--from", "j7"), "name: String should match pattern"),
        (("cover", "t", "--from", "j7", "--sides", "palmar,palmar"), "palmar is listed twice"),
        (("readout", "--rows", "0"), "1 to 256 rows"),
        (("readout", "extra"), "takes no cover name"),
        (("show", "finger1", "--svg", str(tmp_path / "no" / "x.svg")), "cannot write"),
    ]:
        printed = run("sensors", path, *args, code=1)
        assert message in " ".join(printed.split()), (args, printed)
        assert path.read_bytes() == before, args
    # one cover shown alone keeps the read-out board's channels
    shown = run("sensors", path, "show", "finger2")
    assert "row 0 (channel 3)" in shown, "channels are the board's, not renumbered per cover"


def test_hand_edited_sensors_are_checked_on_load(tmp_path):
    shipped = (EXAMPLES / "scissors.json").read_text()
    for old, new, where in [
        ('"gauge": [55.0, 80.0]', '"gauge": [NaN, 80.0]', "$.sensors.covers[0].gauge"),
        ('"gauge": [55.0, 80.0]', '"gauge": [true, 80.0]', "$.sensors.covers[0].gauge[0]"),
        ('"sensing": [[', '"sensing": [[-1, 3], [', "$.sensors.covers[0].sensing[0][0]"),
        ('"name": "thumb"', '"name": "thumb", "colour": "red"', "$.sensors.covers[0].colour"),
    ]:
        path = tmp_path / "s.json"
        path.write_text(shipped.replace(old, new, 1))
        printed = run("sensors", path, "show", code=1)
        assert where in printed, (new, printed)


def test_reshaping_says_when_sensing_stitches_move(tmp_path):
    path = tmp_path / "wing.json"
    shutil.copy(EXAMPLES / "wing_screw.json", path)
    printed = run("shape", path, "lengthen", "--finger", "1", "--by", "0.85")
    assert "sensing stitches now lie on another part of the hand" in printed
    printed = run("shape", path, "lengthen", "--finger", "1", "--by", "0.85")
    assert "choose its sensing stitches again" in printed
    # the other covers' edits still work while one cover waits to be fixed
    run("sensors", path, "cover", "back", "--from", "s2", "--sides", "dorsal")
    run("sensors", path, "select", "back", "--grid", "1x1", "--side", "dorsal")
