"""Cover patterns and stitch meshes: unfolded from the real (deformed) knitting mesh, sized by
the gauge, every face one stitch, and every stitch mapped back onto the hand."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from conftest import ROOT
from handloom.design_file import load_design
from handloom.knit.cover import CoverError, CoverSpec, knit_points, unfold
from handloom.knit.stitch_mesh import Gauge, stitch_mesh
from handloom.make.hand_model import knitting_mesh
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record

ALL_AROUND = ("left", "palmar", "right", "tip")


def _hand(name: str, shaped: bool = True):
    design, record = load_design(ROOT / "examples" / f"{name}.json")
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, name) if shaped else None
    return assembly, shape


@pytest.fixture(scope="module")
def egg():
    return _hand("egg")


def test_a_straight_finger_unfolds_to_its_side_widths_and_length():
    assembly, _ = _hand("wing_screw", shaped=False)
    pattern = unfold(assembly, knit_points(assembly), CoverSpec("c", ALL_AROUND, start="s2"))
    by_side: dict[str, list] = {}
    for patch in pattern.patches:
        by_side.setdefault(patch.side, []).append(patch)
    # three 20 mm sides of 3 solids, then a 20 × 20 tip flap on the palmar side
    assert {s: len(p) for s, p in by_side.items()} == {"left": 3, "palmar": 3, "right": 3, "tip": 1}
    bottom = [p.flat for p in pattern.patches if p.flat[0, 1] == 0]
    assert min(f[:, 0].min() for f in bottom) == pytest.approx(-30)
    assert max(f[:, 0].max() for f in bottom) == pytest.approx(30)
    length = sum(float(np.linalg.norm(p.quad[3] - p.quad[0])) for p in by_side["palmar"])
    assert pattern.height == pytest.approx(length + 20)
    tip = by_side["tip"][0].flat
    assert tip[2, 0] - tip[3, 0] == pytest.approx(20)


def test_every_stitch_lies_on_the_knitting_mesh_with_an_outward_normal(egg):
    assembly, shape = egg
    points = knit_points(assembly, shape)
    mesh = stitch_mesh(unfold(assembly, points, CoverSpec("c", ALL_AROUND, start="j7")))
    surface = knitting_mesh(assembly, shape)
    positions = np.array([s.position for s in mesh.stitches])
    _, distance, _ = trimesh.proximity.closest_point(surface, positions)
    assert distance.max() < 0.05  # mm: on the (deformed) knitting surface
    centre = points[list(dict(assembly.knit.cells)[assembly.design.node("t9").id])].mean(axis=0)
    tips = [s for s in mesh.stitches if s.side == "tip"]
    assert all(np.dot(s.normal, s.position - centre) > 0 for s in tips)
    palmar = np.array([s.normal for s in mesh.stitches if s.side == "palmar"])
    assert (palmar @ palmar.mean(axis=0) > 0).all(), "the palmar side faces one way"


def test_every_face_is_one_stitch_quad_or_pentagon(egg):
    assembly, shape = egg
    points = knit_points(assembly, shape)
    mesh = stitch_mesh(unfold(assembly, points, CoverSpec("c", ALL_AROUND, start="j7")))
    for stitch in mesh.stitches:
        corners = {"knit": 4, "increase": 5, "decrease": 5}[stitch.kind]
        assert len(stitch.polygon) == corners
    # each loop of each course belongs to exactly one face
    places = {(c.index, n) for c in mesh.courses for n in range(c.left, c.right + 1)}
    assert set(mesh.by_place) == places
    assert sum(s.loops for s in mesh.stitches) == mesh.loop_count == len(places)
    counts = mesh.counts()
    assert counts["increase"] > 0 and counts["decrease"] > 0  # the egg's wide tips shape it
    # an increase only where an edge moves out, a decrease only where one moves in
    for s in mesh.stitches:
        if s.kind != "knit":
            before, now = mesh.courses[s.course - 1], mesh.courses[s.course]
            out = now.left < before.left or now.right > before.right
            inward = now.left > before.left or now.right < before.right
            assert out if s.kind == "increase" else inward


def test_courses_hold_what_their_length_holds(egg):
    assembly, shape = egg
    points = knit_points(assembly, shape)
    pattern = unfold(assembly, points, CoverSpec("c", ("palmar",), start="j7"))
    gauge = Gauge(55, 80)
    mesh = stitch_mesh(pattern, gauge)
    assert mesh.course_height == pytest.approx(gauge.course_height, rel=0.05)
    assert len(mesh.courses) == round(pattern.height / gauge.course_height)
    j7 = mesh.courses[5]  # on the 20 mm joint
    assert j7.count == pytest.approx(20 / gauge.stitch_width, abs=1)
    widest = max(c.count for c in mesh.courses)
    assert widest == pytest.approx(30 / gauge.stitch_width, abs=1.5)  # the 1.5× tip
    finer = stitch_mesh(pattern, Gauge(110, 160))
    assert finer.loop_count == pytest.approx(4 * mesh.loop_count, rel=0.1)


def test_a_turned_chain_keeps_its_sides():
    """The scissors' middle finger turns 90° at the knuckle and back at l12: the cover's palmar
    side is still one side of the finger all along."""
    assembly, _ = _hand("scissors", shaped=False)
    points = knit_points(assembly)
    mesh = stitch_mesh(unfold(assembly, points, CoverSpec("c", ("palmar",), start="j11")))
    normals = np.array([s.normal for s in mesh.stitches])
    assert (normals @ normals[0] > 0.99).all()


def test_palm_covers_lay_palm_cells_flat():
    assembly, _ = _hand("water_bottle", shaped=False)
    points = knit_points(assembly)
    pattern = unfold(assembly, points, CoverSpec("p", ("palmar",), palm=("c1", "c4")))
    assert pattern.height == pytest.approx(80)
    mesh = stitch_mesh(pattern)
    assert {s.node for s in mesh.stitches} == {"c1", "c4"}
    assert all(s.normal[2] > 0.99 for s in mesh.stitches)


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (CoverSpec("c", ("left", "right"), start="j7"), "not next to each other"),
        (CoverSpec("c", ("tip",), start="j7"), "at least one of"),
        (CoverSpec("c", ("palmar",), start="k3"), "branches .j7, j10.: say where"),
        (CoverSpec("c", ("palmar",), start="f6", end="t9"), "splits into branches"),
        (CoverSpec("c", ("palmar",), start="j7", end="t12"), "is not below"),
        (CoverSpec("c", ("palmar",), start="x99"), "no node x99"),
        (CoverSpec("c", ("left",), palm=("c1",)), "palmar or dorsal"),
        (CoverSpec("c", ("palmar",), palm=("j7",)), "not a palm cell"),
        (CoverSpec("c", ("palmar",), palm=("c2", "c4")), "in two pieces"),
        (CoverSpec("c", ("sideways",), start="j7"), "unknown side"),
    ],
)
def test_covers_that_cannot_be_made_say_why(egg, spec, message):
    assembly, shape = egg
    with pytest.raises(CoverError, match=message):
        stitch_mesh(unfold(assembly, knit_points(assembly, shape), spec))
