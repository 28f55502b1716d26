"""The built-in components: meshes that print, cages that enclose them, faces that mate."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh

from handloom.parts.cage import CELL_FACES, inside_cell
from handloom.parts.component_library import builtin_model
from handloom.parts.component_model import ComponentModel
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.print_parts import to_trimesh

COMPONENTS = [
    ("wrist", None, False),
    ("palm_connector", None, False),
    ("adduction_knuckle", None, False),
    ("adduction_knuckle", None, True),
    ("no_adduction_knuckle", None, False),
    ("finger_body", None, False),
    ("finger_fork", 2, False),
    ("finger_fork", 3, False),
    ("finger_joint", None, False),
    ("finger_joint", None, True),
    ("finger_phalanx", None, False),
    ("empty", None, False),
    ("square_fingertip", None, False),
    ("solid_finger", None, False),
    ("finger_adapter", None, False),
    ("rounded_fingertip", None, False),
]
IDS = [f"{c}-{b or ''}{'locked' if locked else ''}" for c, b, locked in COMPONENTS]


def model(component: str, branches: int | None, locked: bool) -> ComponentModel:
    found = builtin_model(component, branches, locked)
    assert found is not None
    return found


def test_all_thirteen_reference_components_have_models(grammar: object) -> None:
    from handloom.grammar.rules import Grammar

    assert isinstance(grammar, Grammar)
    components = set(grammar.spec.components)
    assert len(components) == 13
    for component in components:
        assert builtin_model(component, 2, False) is not None, component


@pytest.mark.parametrize(("component", "branches", "locked"), COMPONENTS, ids=IDS)
def test_every_piece_is_a_watertight_solid_inside_the_cage(
    component: str, branches: int | None, locked: bool
) -> None:
    m = model(component, branches, locked)
    cells = [m.cage_vertices[cell] for cell in m.cage_cells]
    for piece in m.pieces(()):
        mesh = to_trimesh(piece.solid)
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume, piece.label
        assert piece.solid.volume() > 0
        assert len([b for b in piece.solid.decompose() if b.volume() > 1e-3]) == 1, piece.label
        inside = np.zeros(len(mesh.vertices), dtype=bool)
        for corners in cells:
            inside |= inside_cell(corners, mesh.vertices, tolerance=2 * DIMENSIONS.mating_overlap)
        assert inside.all(), f"{piece.label}: {(~inside).sum()} vertices outside the cage"


@pytest.mark.parametrize(("component", "branches", "locked"), COMPONENTS, ids=IDS)
def test_the_knitting_mesh_lies_inside_the_cage_and_hugs_the_print(
    component: str, branches: int | None, locked: bool
) -> None:
    m = model(component, branches, locked)
    cells = [m.cage_vertices[cell] for cell in m.cage_cells]
    inside = np.zeros(len(m.knit_vertices), dtype=bool)
    for corners in cells:
        inside |= inside_cell(corners, m.knit_vertices)
    assert inside.all()
    # Snug: the knitting envelope is the printed section's outline, not the cage's.
    print_bounds = np.vstack([to_trimesh(p.solid).bounds for p in m.pieces(())])
    lo, hi = print_bounds.min(axis=0), print_bounds.max(axis=0)
    assert np.all(m.knit_vertices[:, 2] <= hi[2] + 1e-6)
    assert np.all(m.knit_vertices[:, 2] >= lo[2] - 1e-6)


@pytest.mark.parametrize(("component", "branches", "locked"), COMPONENTS, ids=IDS)
def test_ports_are_whole_cell_faces_with_frames_on_their_centres(
    component: str, branches: int | None, locked: bool
) -> None:
    m = model(component, branches, locked)
    faces = {
        frozenset(int(v) for v in cell[list(idx)])
        for cell in m.cage_cells
        for idx in CELL_FACES.values()
    }
    for name, port in m.ports.items():
        assert frozenset(port.cage_face) in faces, name
        corners = m.cage_vertices[list(port.cage_face)]
        centre = corners.mean(axis=0)
        assert np.allclose(port.frame[:3, 3], centre, atol=1e-9), name
        normal = port.frame[:3, 1]
        assert np.allclose((corners - centre) @ normal, 0, atol=1e-9), f"{name}: face not planar"
        # +y points out of the component
        assert np.dot(normal, centre - m.cage_vertices.mean(axis=0)) > 0, name
        knit = m.knit_vertices[list(port.knit_face)]
        assert np.allclose(knit.mean(axis=0), centre, atol=1e-9), f"{name}: knit face off centre"


@pytest.mark.parametrize("branches", [2, 3, 4])
def test_a_fork_has_one_cell_per_branch_and_no_t_junction(branches: int) -> None:
    m = model("finger_fork", branches, False)
    assert len(m.cage_cells) == branches
    # No vertex of one cell lies on an edge or face of another without being its corner.
    for a, b in itertools.permutations(range(branches), 2):
        corners_b = m.cage_vertices[m.cage_cells[b]]
        own = set(m.cage_cells[b].tolist())
        for v in m.cage_cells[a]:
            if int(v) in own:
                continue
            on_b = inside_cell(corners_b, m.cage_vertices[[v]], tolerance=1e-9)[0]
            assert not on_b, f"vertex {v} of cell {a} touches cell {b} off its corners"
    # Neighbouring cells share a whole face: 4 vertices.
    for a in range(branches - 1):
        shared = set(m.cage_cells[a].tolist()) & set(m.cage_cells[a + 1].tolist())
        assert len(shared) in (0, 4)


@pytest.mark.parametrize(
    ("component", "locked"), [("finger_joint", False), ("adduction_knuckle", False)]
)
def test_a_joint_pin_sits_in_its_holes_with_clearance(component: str, locked: bool) -> None:
    m = model(component, None, locked)
    pieces = {p.label: p.solid for p in m.pieces(())}
    assert set(pieces) == {"proximal", "pin", "distal"}
    for label in ("proximal", "distal"):
        assert (pieces[label] ^ pieces["pin"]).volume() < 1e-6, f"the pin cuts the {label} piece"
        assert (
            pieces[label] ^ pieces["proximal" if label == "distal" else "distal"]
        ).volume() < 1e-6
    pin = to_trimesh(pieces["pin"])
    axis = m.kinematics.axis if m.kinematics else None
    assert axis is not None
    extent = pin.extents @ np.abs(axis)
    assert extent == pytest.approx(DIMENSIONS.finger_width, abs=1e-6)
    # The pin is round: its cross-section is a disc of the pin's diameter.
    across = pin.extents[np.abs(axis) < 0.5]
    assert np.allclose(across, DIMENSIONS.pin_diameter, atol=0.01)


def test_a_locked_joint_is_one_rigid_piece() -> None:
    m = model("finger_joint", None, True)
    assert [p.label for p in m.pieces(())] == ["body"]
    assert m.kinematics is None


def test_pieces_are_labelled_by_the_part_they_belong_to() -> None:
    joint = model("finger_joint", None, False)
    labels = [p.label for p in joint.pieces(())]
    assert labels == ["proximal", "pin", "distal"]
    assert joint.kinematics is not None
    assert joint.kinematics.type == "pin flexion"
    assert np.allclose(joint.kinematics.axis, [1, 0, 0])
    knuckle = model("adduction_knuckle", None, False)
    assert knuckle.kinematics is not None and np.allclose(knuckle.kinematics.axis, [0, 0, 1])


def test_the_wrist_has_mounting_holes_and_the_connector_bushing_holes() -> None:
    wrist = to_trimesh(model("wrist", None, False).pieces(())[0].solid)
    connector = to_trimesh(model("palm_connector", None, False).pieces(())[0].solid)
    # Holes make handles: a hollow box with holes through its walls has genus > 0.
    assert wrist.euler_number < 2 and connector.euler_number < 2
    origin = np.array([[0.0, -30.0, 0.0]])
    hits = trimesh.ray.ray_triangle.RayMeshIntersector(wrist).intersects_any(
        origin, [[0.0, 1.0, 0.0]]
    )
    assert not hits[0], "a ray through the mount's cable hole should pass"
    for side in ([1, 0, 0], [0, 1, 0], [-1, 0, 0]):
        start = -np.array(side, dtype=float) * 30
        through = trimesh.ray.ray_triangle.RayMeshIntersector(connector).intersects_any(
            [start], [side]
        )
        assert not through[0], f"no bushing hole along {side}"
