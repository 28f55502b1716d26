"""A motor box for every design the grammar offers (issue 23): the held-out random designs that
ran their servos into the hand now build with every check passing (their box sits behind the
palm on a neck); the largest hands the box drives (eight driven joints) build on the default
printer, their box cut into as many pieces as it needs; hands past the box's limit are never
offered, and ``apply``, ``build`` and ``task run`` say why before any work."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import handloom
from handloom.cli import app
from handloom.design_file import save_design
from handloom.grammar.derivation import apply_step
from handloom.grammar.design import Design, Step
from handloom.grammar.random_derivation import random_design
from handloom.knit.finger_covers import cover_every_finger
from handloom.make.build import build, shaped_parts
from handloom.make.motor_box import wrist_cables
from handloom.parts import solids
from handloom.parts.assembly import assemble
from handloom.parts.box_layout import bend_radii, layout_box
from handloom.parts.box_limits import MOST_SERVOS, BeyondTheMotorBox, too_many_servos
from handloom.parts.box_mount import (
    NECK_DROP,
    NECK_KEEP,
    BoxMount,
    jog_path,
    min_depth,
    neck_blocked_by,
    neck_solid,
)
from handloom.parts.box_solids import box_solids, spool_solid, wrist_holes
from handloom.parts.box_split import BoxSplitError, neck_cuts, neck_lugs, split_box
from handloom.parts.checks import as_written, check_part, edge_uses, intersections, lay_flat
from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
from handloom.parts.fitting_steps import StepCollides, collision_of
from handloom.parts.motor_specs import BOX, DEFAULT_FLANGE, flange_named
from handloom.parts.print_parts import to_trimesh
from handloom.tasks.hand_model import design_hand
from held_out_hands import GRAMMAR, HELD_OUT, five_fingers

LIMIT_HANDS = ["five fingers of three joints", "3x3 palm, six fingers", "all turned",
               "all spreading"]  # fmt: skip
# The largest hands the box drives: two of the four here (a minute or two each); the
# all-turned and all-spreading ones have the same eight-servo box and are built by
# tests/motor_box_table.py (docs/motor-box.md's table).
EIGHT_JOINTS = ["five fingers, eight joints", "3x3 palm, six fingers, eight joints"]


def _builds_clean(design: Design, folder: Path) -> handloom.BuildResult:
    result = build(design, folder, pictures=False, check_knitting=False)
    assert result.problems == [], result.problems
    assert result.box is not None
    return result


@pytest.mark.parametrize("seed", [3, 5, 8, 10])
def test_the_random_designs_that_ran_servos_into_the_hand_build(seed: int, tmp_path: Path) -> None:
    """``handloom random --seed N``: before, their servos ran into the palm or a finger."""
    design = random_design(GRAMMAR, seed, size=24, veto=collision_of)
    result = _builds_clean(design, tmp_path)
    assert result.box is not None and result.box.mount.tiered  # the hand reaches under the wrist
    report = (tmp_path / "report.json").read_text()
    assert '"motor_box"' in report


@pytest.mark.parametrize("name", EIGHT_JOINTS)
def test_the_largest_hands_the_box_drives_build_on_the_default_printer(
    name: str, tmp_path: Path
) -> None:
    grown = HELD_OUT[name]()
    assert grown.refused is None and grown.design.complete
    result = _builds_clean(grown.design, tmp_path)
    box = result.box
    assert box is not None and len(box.layout.motors) == MOST_SERVOS
    pieces = [p.name for p in box.parts if p.name.startswith("motor-box")]
    assert len(pieces) >= 3, pieces  # two halves do not fit the Mark Two: cut between tracks
    assert len(box.pins) >= 4 + 3 * (len(pieces) - 2)


@pytest.mark.parametrize("name", LIMIT_HANDS)
def test_hands_past_the_box_are_never_offered_and_apply_says_why(name: str) -> None:
    grown = HELD_OUT[name]()
    assert grown.refused is not None
    assert f"at most {MOST_SERVOS}" in grown.refused and "18 cables" in grown.refused
    assert sum(j.driven for j in grown.design.joints()) == MOST_SERVOS


def _nine_joints() -> Design:
    """A five-finger hand as the grammar alone allows it (a hand-written file may hold it),
    past the box: nine driven joints."""
    grown = five_fingers((2, 2, 2, 2, 1), fitting=False)
    assert grown.design.complete
    return grown.design


def test_apply_build_and_task_run_refuse_a_hand_past_the_box(tmp_path: Path) -> None:
    design = _nine_joints()
    assert sum(j.driven for j in design.joints()) == MOST_SERVOS + 1
    assert too_many_servos(design) is not None
    with pytest.raises(BeyondTheMotorBox, match="9 driven joints, 18 cables"):
        build(design, tmp_path / "out")
    assert not (tmp_path / "out").exists()  # refused before anything is written
    sensors = cover_every_finger(assemble(design))
    with pytest.raises(BeyondTheMotorBox, match="at most 8"):
        design_hand(design, None, sensors, "nine", "nine.json")
    # The CLI: the step that makes the ninth joint is refused with the reason.
    grown = HELD_OUT["five fingers of three joints"]()
    path = tmp_path / "hand.json"
    save_design(path, grown.design, "reference")
    with pytest.raises(StepCollides):
        handloom.apply_step(grown.design, _refused_step(grown.design))
    step = _refused_step(grown.design)
    result = CliRunner().invoke(app, ["apply", str(path), step.rule, "--at", step.at])
    assert result.exit_code == 1 and "at most 8" in result.output, result.output


def _refused_step(design: Design) -> Step:
    from handloom.grammar.derivation import applicable_steps

    for application in applicable_steps(design):
        updated, change = apply_step(design, application.step)
        why = collision_of(updated, change)
        if why is not None and "driven joints" in why:
            return application.step
    raise AssertionError("no step past the box")


def _closed_as_written(solid: object, what: str) -> None:
    """Closed as the STL holds it: manifold3d keeps apart vertices where a surface touches
    itself, so only the written mesh shows an edge in four faces."""
    mesh = as_written(to_trimesh(solid))
    assert edge_uses(mesh) == (0, 0), what  # every edge in exactly two faces
    assert mesh.is_winding_consistent and mesh.is_volume, what


@pytest.mark.parametrize("count", [5, MOST_SERVOS])  # three and four grooves' pairs a side
def test_every_spool_is_a_closed_two_manifold(count: int) -> None:
    layout = layout_box([f"j{i}" for i in range(count)], ())  # the paper's 10 mm travel
    for motor in layout.motors:
        _closed_as_written(spool_solid(motor, layout)[0], motor.joint)


def test_the_spools_of_real_cable_loops_are_closed_as_written() -> None:
    """`random --seed 1 --size 40` (seven servos): spool-k2's anchor slot ran tangent to its
    channel and left a wall of no thickness, two edges in four faces in its STL."""
    design = random_design(GRAMMAR, 1, size=40, veto=collision_of)
    assembly, _, parts = shaped_parts(design, None, lambda what, done, total: None)
    _, local = wrist_cables(assembly, parts)
    layout = layout_box([j.node for j in assembly.joints if j.driven], local)
    assert "k2" in {motor.joint for motor in layout.motors}
    for motor in layout.motors:
        _closed_as_written(spool_solid(motor, layout)[0], motor.joint)


def test_the_neck_bends_every_cable_gently_back_into_its_plane() -> None:
    mount = BoxMount(NECK_DROP, min_depth() + 15.0)
    for z in np.linspace(-4.4, 4.4, 9):
        path = jog_path(1.1, float(z), mount)
        assert bend_radii(path).min() >= BOX.min_bend_radius
        assert path[0, 2] == pytest.approx(z - mount.depth) and path[-1, 2] == pytest.approx(z)
        assert np.allclose(path[:, 0], 1.1)  # each cable stays in its own (y, z) plane


def test_a_part_in_the_necks_column_is_named() -> None:
    clear = {"beside": (np.array([20.0, -60.0, -12.0]), np.array([60.0, -20.0, 12.0]))}
    assert neck_blocked_by(clear) is None
    under = {"tip": (np.array([-28.0, -45.0, -12.0]), np.array([2.8, -30.0, 12.0]))}
    assert neck_blocked_by(under) == "tip"


def test_a_finger_that_would_swing_into_the_box_stops_short_of_it() -> None:
    """``random --seed 13``'s finger on j13 hangs beside the tier behind the palm: flexed to its
    90° it would pass through the box. Its free range ends where it meets the box, at rest it
    clears it; the simulation made without a build gets the same range."""
    from handloom.make.build import hand_ranges
    from handloom.make.motor_box import motor_box
    from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
    from handloom.parts.joint_ranges import _hits, free_ranges
    from handloom.parts.motor_specs import DEFAULT_FLANGE, flange_named
    from handloom.sim.from_design import design_sim_model

    design = random_design(GRAMMAR, 13, size=24, veto=collision_of)
    assembly, _, parts = shaped_parts(design)
    alone = free_ranges(assembly, parts)
    ranges = hand_ranges(assembly, parts)
    assert alone["j13"] == (0.0, 90.0) and ranges["j13"][1] < 30.0
    assert {k: v for k, v in ranges.items() if k != "j13"} == {
        k: v for k, v in alone.items() if k != "j13"
    }
    box = motor_box(assembly, parts, flange_named(DEFAULT_FLANGE), PRINTERS[DEFAULT_PRINTER])
    joint = next(j for j in assembly.joints if j.node == "j13")
    moving = [p.solid for p in parts.parts if p.name == joint.child]
    boxed = [p.solid for p in box.parts]
    assert not _hits(joint, ranges["j13"][1], moving, boxed)
    assert _hits(joint, ranges["j13"][1] + 2.0, moving, boxed)
    model = design_sim_model(design)
    simulated = next(j for j in model.joints if j.name == "j13")
    assert np.degrees(simulated.range[1]) == pytest.approx(ranges["j13"][1], abs=0.01)


def test_a_neck_longer_than_the_printer_is_cut_across_and_pinned() -> None:
    """``random --size 40 --seed 21``: its box behind a tall palm stood on a 252 mm neck, 316 mm
    deep in all, and no cut between its tracks made pieces that fit the Mark Two. Here a
    two-servo box on a 340 mm neck (no cut between tracks is possible) must be cut across the
    neck twice; every piece fits and is closed, the lugs stay in the wrist's column."""
    printer = PRINTERS[DEFAULT_PRINTER]
    flange = flange_named(DEFAULT_FLANGE)
    layout = layout_box(["j0", "j1"], ())
    mount = BoxMount(NECK_DROP, 340.0)
    neck = neck_solid(mount, wrist_holes()).transform(np.linalg.inv(mount.matrix())[:3].tolist())
    box = solids.union([box_solids(layout, flange).box, neck])
    assert lay_flat(to_trimesh(box), printer) is None
    with pytest.raises(BoxSplitError):  # the box's own cuts alone cannot make it fit
        split_box(box, layout, flange, printer)
    pieces, pins = split_box(box, layout, flange, printer, mount)
    names = [name for name, _ in pieces]
    assert names == ["left", "right", "left-neck", "left-neck-2", "right-neck", "right-neck-2"]
    assert len(pins) == 4 + 2 * 2  # the halves' four, two lugs a cut across the neck
    for name, piece in pieces:
        report = check_part(name, piece, to_trimesh(solids.rounded_to_float32(piece)), printer)
        assert report.problems == [], (name, report.problems)
    lost = box - solids.union(p for _, p in pieces)  # only the pins' holes: the pins fill them
    assert lost.volume() < sum(p.volume() for p in pins)
    for a, b, volume in intersections(dict(pieces) | {f"pin {i}": p for i, p in enumerate(pins)}):
        pytest.fail(f"{a} and {b} overlap by {volume:.3g} mm³")
    (x0, y0), (x1, y1) = NECK_KEEP  # the wrist frame's: the box's is `drop` higher
    for z in neck_cuts(mount, 2) or ():
        for lug, _, _ in neck_lugs(mount, z):
            lo, hi = np.asarray(lug.bounding_box()).reshape(2, 3)
            assert x0 <= lo[0] and hi[0] <= x1
            assert y0 + mount.drop <= lo[1] and hi[1] <= y1 + mount.drop
