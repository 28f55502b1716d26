"""Sensing points lie on the printed hand, in any shape: on random designs, after a random shape
edit, every point of the sensor map is one knitted layer out from the deformed printed surface
(the cover sits on the part; the rows and columns layers cross one layer's thickness out)."""

from __future__ import annotations

import numpy as np
import trimesh
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from handloom.design_file import CoverRecord, ReadoutRecord
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.knit.cover import CoverError, knit_points
from handloom.knit.printed_surface import LAYER_THICKNESS
from handloom.knit.programs import cover_mesh, knit_cover
from handloom.knit.sensor_map import sensor_map
from handloom.knit.sensor_selection import grid_selection
from handloom.parts.assembly import assemble
from handloom.parts.fitting_steps import collision_of
from handloom.parts.print_parts import print_parts
from handloom.shape.control_points import ShapeRefused, rest_shape
from handloom.shape.deformed_parts import deform_parts
from handloom.shape.edits import Edit, apply_edit, finger_nodes
from reference_dat_cases import chain_starts

GRAMMAR = reference_grammar()
# The deformed print mesh is the rest mesh refined to 3 mm edges, each vertex mapped: between
# vertices it is flat, so it strays from the mapped surface by a few hundredths of a millimetre.
MESH_TOLERANCE = 0.05  # mm


@st.composite
def shaped_covers(draw: st.DrawFn):
    seed = draw(st.integers(min_value=0, max_value=2**32 - 1))
    design = random_design(
        GRAMMAR, seed, size=draw(st.integers(8, 24)),
        veto=collision_of,
    )  # fmt: skip
    assembly = assemble(design)
    starts = chain_starts(assembly)
    assume(starts)
    start = draw(st.sampled_from(starts))
    try:
        finger = next(f for f in range(1, 12) if assembly.design.node(start).id in
                      finger_nodes(assembly, f))  # fmt: skip
    except (StopIteration, ShapeRefused):
        assume(False)
        raise
    op = draw(st.sampled_from(["lengthen", "widen", "taper", "bend"]))
    amount = draw(st.floats(0.8, 1.4))
    by = amount if op != "bend" else (amount - 1) * 40
    try:
        shape = apply_edit(assembly, rest_shape(assembly), Edit(op, finger=finger, by=by))
    except ShapeRefused:
        assume(False)
        raise
    record = CoverRecord(name="c", start=start, sides=("left", "palmar", "right", "tip"))
    try:
        mesh = cover_mesh(assembly, knit_points(assembly, shape), record)
        sensing = grid_selection(mesh, 3, 2, "palmar")
    except CoverError:
        assume(False)
        raise
    return assembly, shape, record.model_copy(update={"sensing": tuple(sensing)})


@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])  # fmt: skip
@given(shaped_covers())
def test_every_sensing_point_lies_one_layer_out_from_the_deformed_print(case):
    assembly, shape, record = case
    try:
        knit = knit_cover(assembly, knit_points(assembly, shape), record)
    except CoverError:
        assume(False)
        return
    mapping = sensor_map(assembly, [knit], ReadoutRecord(rows=32, columns=32), shape)
    assume(mapping["points"])
    parts, _ = deform_parts(assembly, print_parts(assembly), shape)
    surface = trimesh.util.concatenate([p.mesh() for p in parts.parts])
    positions = np.array([p["position"] for p in mapping["points"]])
    normals = np.array([p["normal"] for p in mapping["points"]])
    _, distance, _ = trimesh.proximity.closest_point(surface, positions)
    assert distance.max() <= LAYER_THICKNESS + MESH_TOLERANCE, distance
    # one layer out along the normal is where the fabric sits on the print
    _, under, _ = trimesh.proximity.closest_point(surface, positions - LAYER_THICKNESS * normals)
    assert under.max() <= MESH_TOLERANCE, under
    assert np.allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-2)
