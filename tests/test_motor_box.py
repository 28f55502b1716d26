"""The motor box (issue 16): on the four paper hands and on random designs, every servo fits its
track over its whole travel, every cable bends no tighter than the minimum and runs clear, every
box part passes the part checks, the wrist plate's screws pass through the palm's holes, and the
box's parts slice in PrusaSlicer."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from handloom.grammar.design import Design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.make.motor_box import MotorBox, box_mass_g, box_problems, motor_box
from handloom.make.slicer import find_slicer, slice_part
from handloom.paper.hands import PAPER_HANDS
from handloom.parts import solids
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.box_layout import (
    FACE_Y,
    HOLE_RADIUS,
    PLATE_BOTTOM,
    BoxLayoutError,
    bend_radii,
    layout_box,
    travel_for,
)
from handloom.parts.box_solids import (
    back_plate_y,
    box_solid,
    flange_centre_z,
    servo_envelope,
    wrist_holes,
)
from handloom.parts.cable_checks import blocked_cables
from handloom.parts.cables import Cable
from handloom.parts.checks import INTERSECTION_TOLERANCE, check_part
from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
from handloom.parts.fitting_steps import collision_of
from handloom.parts.motor_specs import (
    BOX,
    DEFAULT_FLANGE,
    FLANGES,
    INSERT_DEPTH,
    UnknownFlange,
    flange_named,
)
from handloom.parts.print_parts import PartsResult, print_parts, to_trimesh

PRINTER = PRINTERS[DEFAULT_PRINTER]


@cache
def _built(name: str) -> tuple[Assembly, PartsResult, MotorBox]:
    assembly = assemble(PAPER_HANDS[name].design())
    parts = print_parts(assembly)
    return assembly, parts, motor_box(assembly, parts, flange_named(DEFAULT_FLANGE), PRINTER)


def _overlap(a: solids.Solid, b: solids.Solid) -> float:
    return float((a ^ b).volume())


@pytest.mark.parametrize("hand", sorted(PAPER_HANDS))
def test_the_paper_hands_boxes_pass_every_check(hand: str) -> None:
    assembly, parts, box = _built(hand)
    driven = [j.node for j in assembly.joints if j.driven]
    assert [m.joint for m in box.layout.motors] == driven  # one servo per cable loop
    assert box_problems(box, {p.name: p.solid for p in parts.parts}) == []
    # Every box part's part checks (watertight, one body, walls, fits): test_build.py builds
    # the four hands, whose build fails on any of them.
    spools = [p for p in box.parts if p.name.startswith("spool-")]
    for part in spools[:2]:  # the part most likely to fail them: anchors, grooves, screws
        report = check_part(part.name, part.solid, part.mesh(), PRINTER)
        assert report.problems == [] and report.bodies == 1, part.name


@pytest.mark.parametrize("hand", ["egg", "water_bottle"])
def test_every_servo_fits_its_track_over_its_whole_travel(hand: str) -> None:
    _, parts, box = _built(hand)
    motors = box.layout.motors
    walls = {p.name: p.solid for p in box.parts if not p.name.startswith("spool-")}
    walls |= {p.name: p.solid for p in parts.parts}
    for motor in motors:
        assert motor.travel >= BOX.min_travel
        for slid in np.linspace(0.0, motor.travel, 4):
            here = servo_envelope(motor, box.layout, float(slid))
            for name, wall in walls.items():
                assert _overlap(here, wall) <= INTERSECTION_TOLERANCE, (motor.joint, slid, name)
            for other in motors:
                if other is motor:
                    continue
                for far in (0.0, other.travel):
                    there = servo_envelope(other, box.layout, far)
                    assert _overlap(here, there) <= INTERSECTION_TOLERANCE, (motor.joint, slid)


def test_travel_takes_up_stretch_and_knots_and_grows_with_the_loop() -> None:
    assert travel_for(100.0) == BOX.min_travel
    long = 20_000.0  # a 20 m loop stretches more than the minimum travel takes up
    stretch = long * BOX.tension / BOX.cable_stiffness
    assert travel_for(long) >= (stretch + 2 * BOX.knot_take_up + BOX.bedding_in * long) / 2


@pytest.mark.parametrize("hand", ["egg", "scissors"])
def test_every_cable_bends_gently_and_enters_the_palms_cable_hole(hand: str) -> None:
    _, parts, box = _built(hand)
    palm = next(p for p in parts.parts if "w0" in p.nodes)
    for cable in box.cables:
        assert bend_radii(cable.path).min() >= BOX.min_bend_radius - 1e-6
        end = cable.path[-1]
        assert end[1] == pytest.approx(FACE_Y)
        assert np.hypot(end[0], end[2]) <= HOLE_RADIUS - BOX.cable_radius
        # On through the palm's mounting wall: the cable's way into the palm is clear too.
        onward = np.vstack([cable.path, end + np.array([0.0, 5.0, 0.0])])
        probe = Cable(cable.joint, cable.side, onward, ())
        assert blocked_cables((probe,), {palm.name: palm.solid}) == []


def test_each_box_cable_continues_a_cable_of_the_hand() -> None:
    _, parts, box = _built("egg")  # its knuckles k3, k5 are driven: positive and negative
    hand = {(c.joint, c.side): c.path[0] for c in parts.routing.cables}
    assert sorted(hand) == sorted((c.joint, c.side) for c in box.cables)
    for cable in box.cables:  # each ends where its hand cable starts, in the wrist's hole
        start = hand[(cable.joint, cable.side)]
        assert cable.path[-1][1] == pytest.approx(start[1])
        assert np.linalg.norm((cable.path[-1] - start)[[0, 2]]) < HOLE_RADIUS


def test_a_cable_through_material_is_caught() -> None:
    _, _, box = _built("water_bottle")
    cable = box.cables[0]
    straight = Cable(cable.joint, cable.side, cable.path[[0, -1]], ())  # no guide: a chord
    found = blocked_cables((straight,), {p.name: p.solid for p in box.parts})
    assert found, "a cable cut straight across the spool and the plate must be blocked"


@pytest.mark.parametrize("hand", ["egg", "wing_screw"])
def test_the_wrist_plates_screws_pass_into_the_palms_holes(hand: str) -> None:
    _, parts, box = _built(hand)
    palm = next(p for p in parts.parts if "w0" in p.nodes).solid
    plate = [p.solid for p in box.parts if p.name.startswith("motor-box")]
    for x, z in wrist_holes():
        # An M3 screw (3 mm) from the box's side through the plate into the palm's insert...
        screw = solids.cylinder((x, PLATE_BOTTOM - 0.5, z), (x, FACE_Y + INSERT_DEPTH, z), 1.5)
        assert all(_overlap(screw, s) <= INTERSECTION_TOLERANCE for s in [palm, *plate])
        # ...and the palm's hole is no wider than the insert's: material all round it.
        wider = solids.cylinder((x, FACE_Y + 0.5, z), (x, FACE_Y + 3.0, z), 2.6)
        assert _overlap(wider, palm) > 1.0


def test_the_box_mass_counts_its_servos_and_its_printed_parts() -> None:
    _, _, box = _built("egg")
    printed = sum(to_trimesh(p.solid).volume for p in box.parts) * 1.2e-3  # Onyx, g/mm³
    assert box_mass_g(box) == pytest.approx(printed + 6 * 82.0, rel=1e-6)


def test_a_box_with_no_servos_is_a_plain_adapter() -> None:
    _, _, box = _built("wing_screw")
    assert box.layout.motors == () and box.cables == ()
    assert [p.name for p in box.parts] == ["motor-box"]


@pytest.mark.parametrize("key", sorted(FLANGES))
def test_every_flange_has_clear_screw_holes_in_the_back_plate(key: str) -> None:
    flange = FLANGES[key]
    assembly, parts, _ = _built("water_bottle")
    layout = layout_box([j.node for j in assembly.joints if j.driven], parts.routing.cables)
    body = box_solid(layout, flange)
    back, zc = back_plate_y(layout), flange_centre_z(flange)
    r = flange.pitch_circle / 2
    for k in range(flange.screws):
        a = np.radians(45.0 + 360.0 * k / flange.screws)
        x, z = r * np.cos(a), zc + r * np.sin(a)
        screw = solids.cylinder((x, back - BOX.back_plate - 1, z), (x, back + 1, z),
                                flange.clearance / 2 - 0.2)  # fmt: skip
        assert _overlap(screw, body) <= INTERSECTION_TOLERANCE, (key, k)
        solid_plate = solids.cylinder((x, back - 6, z), (x, back - 2, z), flange.clearance)
        assert _overlap(solid_plate, body) > 1.0  # the hole is in a plate, not in the air
    low = float(np.asarray(body.bounding_box())[1])
    assert low == pytest.approx(back - BOX.back_plate - flange.spigot_height, abs=0.01)


def test_an_unknown_flange_names_the_known_ones() -> None:
    with pytest.raises(UnknownFlange, match="iso-9409-1-50-4-M6"):
        flange_named("kuka")


def test_more_servos_than_the_cable_hole_passes_are_refused() -> None:
    # 12 servos, 6 a side: 12 cables on each guide edge (the message once said 24).
    with pytest.raises(BoxLayoutError, match=r"^12 cables on one side.*at most 8 fit"):
        layout_box([f"j{i}" for i in range(12)], ())
    with pytest.raises(BoxLayoutError, match=r"^10 cables on one side"):
        layout_box([f"j{i}" for i in range(9)], ())


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          derandomize=True)  # fmt: skip
@given(st.integers(min_value=0, max_value=2**32 - 1), st.integers(min_value=2, max_value=40))
def test_random_designs_get_a_box_whose_servos_and_cables_fit(seed: int, size: int) -> None:
    """Every design ``rules`` offers, of every size ``handloom random`` makes, gets a box that
    passes every check: none is left over (a hand past the box is never offered)."""
    design: Design = random_design(reference_grammar(), seed, size=size, veto=collision_of)
    assembly = assemble(design)
    parts = print_parts(assembly)
    box = motor_box(assembly, parts, flange_named(DEFAULT_FLANGE), PRINTER)
    assert box_problems(box, {p.name: p.solid for p in parts.parts}) == []
    for cable in box.cables:
        assert bend_radii(cable.path).min() >= BOX.min_bend_radius - 1e-6
    for part in box.parts:
        if part.name.startswith("spool-") or part.name.startswith("motor-box"):
            report = check_part(part.name, part.solid, part.mesh(), PRINTER)
            assert report.problems == [], part.name
            mesh = part.mesh()
            assert mesh.is_volume and mesh.is_winding_consistent, part.name  # closed 2-manifold


@pytest.mark.skipif(find_slicer() is None, reason="PrusaSlicer is not installed")
def test_the_box_parts_slice_in_prusaslicer(tmp_path: Path) -> None:
    _, _, box = _built("water_bottle")
    for part in box.parts[:3]:  # the box, a strap, a spool
        stl = tmp_path / f"{part.name}.stl"
        report = check_part(part.name, part.solid, part.mesh(), PRINTER)
        assert report.orientation is not None
        mesh = to_trimesh(part.solid)
        mesh.apply_transform(report.orientation.transform)
        mesh.export(stl)
        estimate = slice_part(stl, tmp_path / f"{part.name}.gcode", bed=PRINTER.build_volume)
        assert estimate.minutes > 0 and estimate.filament_g is not None, part.name
