"""``handloom sim export`` and ``handloom build`` write sim/; a bad design gets a clear error and
no files; the convex pieces of an unchanged part are read back from the cache."""

from __future__ import annotations

import csv
import json

import mujoco
import pytest

from cli_helpers import run
from conftest import ROOT
from handloom.grammar.design import empty_design
from handloom.grammar.rules import reference_grammar
from handloom.make.build import IncompleteDesign
from handloom.parts.motor_specs import SERVO
from handloom.sim import collision
from handloom.sim.export import write_sim
from handloom.sim.from_design import design_sim_model
from handloom.sim.model import SimModelError
from sim_hands import design_of


@pytest.fixture(autouse=True)
def _cache_in_tmp(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))


def test_sim_export_writes_mjcf_urdf_and_meshes(tmp_path):
    out = tmp_path / "sim"
    output = run("sim", "export", ROOT / "examples" / "wing_screw.json", "-o", out)
    assert "1 bodies, 0 hinges, 0 motors, 0 cables, 9 sensing points (9 touch sites)" in output
    assert (out / "hand.xml").exists() and (out / "hand.urdf").exists()
    assert {p.name for p in (out / "meshes").glob("*.stl")} >= {"palm.stl", "palm-hull0.stl"}
    model = mujoco.MjModel.from_xml_path(str(out / "hand.xml"))
    assert model.nsensor == 9 and model.opt.timestep == 0.0005
    assert list((tmp_path / "cache" / "handloom" / "collision").glob("*.npz"))


def test_build_writes_sim_with_the_boms_mass(tmp_path):
    out = tmp_path / "wing"
    output = run("build", ROOT / "examples" / "wing_screw.json", "-o", out, "--no-pictures",
                 "--no-check-knitting")  # fmt: skip
    assert "simulation: 1 bodies" in output and "sim/hand.xml" in output
    with (out / "bom.csv").open() as handle:
        rows = [r for r in csv.DictReader(handle) if r["kind"] == "printed"]
    printed = sum(float(r["mass_g"]) * int(r["quantity"]) for r in rows)
    # The BOM's printed rows include the motor box's parts, which hang from the arm, not the
    # hand: the report gives the box's mass (its printed parts and its servos).
    box = json.loads((out / "report.json").read_text())["motor_box"]
    hand = printed - (box["mass_g"] - SERVO.mass_g * len(box["motors"]))
    model = mujoco.MjModel.from_xml_path(str(out / "sim" / "hand.xml"))
    assert mujoco.mj_getTotalmass(model) * 1000 == pytest.approx(hand, rel=0.01)
    assert not list((out / "sim").glob("*.png"))  # --no-pictures draws nothing
    assert "## In simulation" in (out / "assembly.md").read_text()
    assert "sim/hand.xml" not in run("build", ROOT / "examples" / "wing_screw.json", "-o",
                                     tmp_path / "plain", "--no-pictures", "--no-check-knitting",
                                     "--no-sim")  # fmt: skip
    assert not (tmp_path / "plain" / "sim").exists()


def test_an_incomplete_design_is_refused_and_nothing_is_written(tmp_path):
    design = tmp_path / "d.json"
    run("new", design)
    run("apply", design, "Rp1", "--at", "W0", "--side", "up")
    output = run("sim", "export", design, "-o", tmp_path / "out", code=1)
    assert "not complete" in output and "W0, C1, P" in output
    assert not (tmp_path / "out").exists()
    with pytest.raises(IncompleteDesign):
        design_sim_model(empty_design(reference_grammar()))


def test_a_part_that_cannot_be_decomposed_is_named_and_the_old_folder_stays(tmp_path, monkeypatch):
    design, shape, sensors = design_of("wing_screw")
    target = tmp_path / "sim"
    target.mkdir()
    (target / "hand.xml").write_text("the old model")
    monkeypatch.setattr(collision, "_pieces", lambda vertices, cells: [])
    with pytest.raises(SimModelError, match="part palm: no convex piece"):
        write_sim(design_sim_model(design, shape, sensors), target)
    assert (target / "hand.xml").read_text() == "the old model"
    assert [p.name for p in tmp_path.iterdir()] == ["sim"]  # no staging folder left


def test_a_model_mujoco_refuses_leaves_no_partial_files(tmp_path, monkeypatch):
    from handloom.sim import export

    design, shape, sensors = design_of("wing_screw")
    model = design_sim_model(design, shape, sensors)
    monkeypatch.setattr(export, "mjcf", lambda *a, **k: "<mujoco><worldbody><geom/></mujoco>")
    with pytest.raises(export.SimExportError, match="MuJoCo refused the model"):
        write_sim(model, tmp_path / "sim")
    assert list(tmp_path.iterdir()) == []


def test_unchanged_parts_are_read_from_the_cache(tmp_path, monkeypatch):
    design, shape, sensors = design_of("wing_screw")
    cache = tmp_path / "pieces"
    first = design_sim_model(design, shape, sensors, cache=cache)

    def refuse(vertices, cells):
        raise AssertionError("decomposed again")

    monkeypatch.setattr(collision, "_pieces", refuse)
    again = design_sim_model(design, shape, sensors, cache=cache)
    assert [len(b.hulls) for b in again.bodies] == [len(b.hulls) for b in first.bodies]
    for a, b in zip(first.bodies, again.bodies, strict=True):
        for h1, h2 in zip(a.hulls, b.hulls, strict=True):
            assert (h1 == h2).all()
    with pytest.raises(AssertionError, match="decomposed again"):
        design_sim_model(design, shape, sensors, cache=tmp_path / "empty")


def test_sim_export_draws_the_model_offscreen(tmp_path):
    import numpy as np
    from PIL import Image

    png = tmp_path / "hand.png"
    run("sim", "export", ROOT / "examples" / "wing_screw.json", "-o", tmp_path / "sim",
        "--png", png)  # fmt: skip
    image = np.asarray(Image.open(png).convert("RGB"), dtype=float)
    assert image.shape == (480, 640, 3)
    # the part's yellow is drawn: many pixels far from the background's colour
    background = image[0, 0]
    assert (np.abs(image - background).sum(axis=2) > 60).mean() > 0.02
    yellow = (image[..., 0] > 120) & (image[..., 2] < image[..., 0] * 0.7)
    assert yellow.mean() > 0.01
