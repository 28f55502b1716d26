"""Properties of covers on random designs: whatever chain, sides, gauge and stitches are chosen,
both programs run clean on the virtual machine and knit the stitch mesh, the DAT files are the
reference back end's (where it can run here: KNITOUT_TO_DAT), and the sensor map agrees with the
matrix and the hand."""

from __future__ import annotations

import numpy as np
import trimesh
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import reference_back_end
from handloom.design_file import CoverRecord, ReadoutRecord
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.knit.carriage_passes import passes
from handloom.knit.cover import CoverError, knit_points
from handloom.knit.dat import read_image
from handloom.knit.printed_surface import LAYER_THICKNESS
from handloom.knit.programs import LAYERS, check_on_machine, cover_mesh, knit_cover
from handloom.knit.sensor_map import sensor_map
from handloom.knit.sensor_matrix import sensor_matrix
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.fitting_steps import collision_of
from handloom.parts.print_parts import print_parts
from reference_dat_cases import AROUND, chain_starts

GRAMMAR = reference_grammar()
# Derandomized so CI sees the same examples each run; each runs real programs on the machine.
SETTINGS = settings(
    max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)


@st.composite
def covers(draw: st.DrawFn) -> tuple[Assembly, CoverRecord]:
    seed = draw(st.integers(min_value=0, max_value=2**32 - 1))
    design = random_design(
        GRAMMAR, seed, size=draw(st.integers(6, 18)),
        veto=collision_of,
    )  # fmt: skip
    assembly = assemble(design)
    starts = chain_starts(assembly)
    assume(starts)
    first = draw(st.integers(0, 3))
    count = draw(st.integers(1, 4))
    sides = tuple(AROUND[(first + k) % 4] for k in range(count))
    if draw(st.booleans()):
        sides += ("tip",)
    record = CoverRecord(
        name="c",
        start=draw(st.sampled_from(starts)),
        sides=sides,  # type: ignore[arg-type]
        gauge=(draw(st.integers(20, 45)), draw(st.integers(25, 60))),
    )
    try:
        mesh = cover_mesh(assembly, knit_points(assembly), record)
    except CoverError:
        assume(False)
        raise
    stitches = draw(
        st.lists(st.sampled_from([(s.course, s.needle) for s in mesh.stitches]), max_size=6)
    )
    needles = sorted({n for _, n in stitches})[:4]
    chosen = tuple(sorted({(c, n) for c, n in stitches if n in needles}))
    try:  # a stitch on an edge the next course shapes is refused, with its reason
        sensor_matrix(mesh, list(chosen))
    except CoverError:
        assume(False)
    return assembly, record.model_copy(update={"sensing": chosen})


@SETTINGS
@given(covers())
def test_any_cover_knits_clean_and_maps_consistently(case):
    assembly, record = case
    knit = knit_cover(assembly, knit_points(assembly), record)
    check_on_machine(knit)  # no error, no warning, and the loops the mesh says
    live = reference_back_end.unavailable() is None  # else tests/data/reference_dat checks
    for layer in LAYERS:
        image = read_image(knit.dat[layer])  # 5 + 3 rows below the passes, 3 + 8 above
        assert image.height == len(passes(knit.programs[layer])) + 19
        if live:
            assert knit.dat[layer] == reference_back_end.reference_dat(knit.programs[layer])
    mapping = sensor_map(assembly, [knit], ReadoutRecord(rows=32, columns=32))
    realised = {(p["stitch"]["course"], p["stitch"]["needle"]) for p in mapping["points"]}
    assert realised >= set(record.sensing)
    assert {p["asked"] for p in mapping["points"] if (p["stitch"]["course"],
            p["stitch"]["needle"]) in set(record.sensing)} <= {True}  # fmt: skip
    for point in mapping["points"]:
        stitch = knit.mesh.stitch_at(point["stitch"]["course"], point["stitch"]["needle"])
        assert stitch is not None and stitch.node == point["node"]
        assert abs(np.linalg.norm(point["normal"]) - 1) < 1e-2
    if mapping["points"]:  # on the printed hand, one layer out (shaped: test_sensor_surface.py)
        surface = trimesh.util.concatenate([p.mesh() for p in print_parts(assembly).parts])
        at = np.array([p["position"] for p in mapping["points"]])
        _, distance, _ = trimesh.proximity.closest_point(surface, at)
        assert distance.max() <= LAYER_THICKNESS + 0.01
    assert len({(p["row_channel"], p["column_channel"]) for p in mapping["points"]}) == len(
        mapping["points"]
    )
