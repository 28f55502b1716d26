"""The knitting programs whose DAT the reference back end (CMU's knitout-to-dat.js) wrote for
``tests/data/reference_dat``: every program of the four paper hands, a few coarse covers (one
with a stitch number other than the default), covers on random designs as the property tests
draw them, and random knitout that uses what handloom's programs do not yet.

``tests/regenerate_reference_dat.py`` writes them; ``tests/test_dat_reference.py`` holds our
encoder to them.
"""

from __future__ import annotations

import gzip
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import Any

from handloom.design_file import CoverRecord, load_design
from handloom.discrete import Rounding, watch
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import reference_grammar
from handloom.knit.cover import CoverError, knit_points
from handloom.knit.knitout import KnitSettings
from handloom.knit.programs import LAYERS, cover_mesh, knit_cover, knit_covers
from handloom.knit.sensor_matrix import sensor_matrix
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.fitting_steps import collision_of
from handloom.shape.record import shape_from_record
from random_knitout import random_knitout

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "reference_dat"
PAPER_HANDS = ("egg", "wing_screw", "water_bottle", "scissors")
AROUND = ("left", "palmar", "right", "dorsal")
RANDOM_KNITOUT_SEEDS = (0, 3, 7, 11, 19, 23)  # among them beds wider than one 255-pixel run
# (design seed, sides, gauge) of covers on random designs; the stitches are picked below
PROPERTY_COVERS = (
    (1, ("left", "palmar", "right", "tip"), (30, 40)),
    (5, ("palmar", "right"), (25, 35)),
    (12, ("dorsal", "left", "palmar", "right", "tip"), (40, 55)),
)

# Coarse gauges keep these quick; the paper hands' own covers are full gauge.
COVERS: list[tuple[str, dict[str, Any]]] = [
    ("wing_screw", {"name": "palm-only", "start": "s2", "sides": ("palmar",),
                    "gauge": (30, 40), "sensing": ((10, 14), (30, 14), (30, 11))}),
    ("scissors", {"name": "turned", "start": "j11", "sides": ("right", "dorsal"),
                  "gauge": (30, 40), "sensing": ((5, 15),)}),
    ("water_bottle", {"name": "palm", "palm": ("c1", "c4"), "sides": ("dorsal",),
                      "gauge": (25, 30), "sensing": ((3, 12), (12, 12), (12, 15))}),
    ("egg", {"name": "around", "start": "j10",
             "sides": ("left", "palmar", "right", "dorsal", "tip"),
             "gauge": (30, 40), "sensing": ((8, 20), (8, 24), (20, 20))}),
]  # fmt: skip
STITCH_NUMBER_COVER = 3  # COVERS[3] is also knitted at stitch number 7


def shaped_hand(hand: str) -> tuple[Any, Any, Any]:
    design, record = load_design(ROOT / "examples" / f"{hand}.json")
    assembly = assemble(design)
    return assembly, shape_from_record(assembly, record.shape, hand), record


def knit_coarse(hand: str, settings: KnitSettings | None = None, **cover: Any) -> Any:
    assembly, shape, _ = shaped_hand(hand)
    return knit_cover(assembly, knit_points(assembly, shape), CoverRecord(**cover), settings)


def chain_starts(assembly: Assembly) -> list[str]:
    """Finger components from which one unbranched chain of single-cell parts runs to a tip."""
    design = assembly.design
    starts = []
    for node_id, placed in assembly.placed.items():
        node, ok = design.nodes[node_id], True
        while ok:
            model = assembly.placed[node.id].model
            ok = not model.hollow and len(model.knit_cells) == 1
            children = [c for _, c in design.ordered_children(node)]
            if len(children) != 1:
                ok = ok and not children
                break
            node = children[0]
        if ok and design.nodes[node_id].parent is not None:
            starts.append(placed.name)
    return sorted(starts)


def property_cover(seed: int, sides: tuple[str, ...], gauge: tuple[int, int]) -> Any:
    """A cover on a random design, as the property test draws one: the first chain that takes
    it, with up to three sensing stitches spread over the mesh that the matrix accepts."""
    grammar = reference_grammar()
    design = random_design(grammar, seed, size=12,
                           veto=collision_of)  # fmt: skip
    assembly = assemble(design)
    points = knit_points(assembly)
    for start in chain_starts(assembly):
        record = CoverRecord(name=f"random{seed}", start=start, sides=sides, gauge=gauge)  # type: ignore[arg-type]
        try:
            mesh = cover_mesh(assembly, points, record)
        except CoverError:
            continue
        stitches = mesh.stitches
        picks = [stitches[len(stitches) * k // 4] for k in (1, 2, 3)]
        chosen: list[tuple[int, int]] = []
        for s in picks:
            try:
                sensor_matrix(mesh, [*chosen, (s.course, s.needle)])
            except CoverError:
                continue
            chosen.append((s.course, s.needle))
        record = record.model_copy(update={"sensing": tuple(chosen)})
        return knit_cover(assembly, points, record, mesh=mesh)
    raise CoverError(f"random design {seed}: no chain takes a {'+'.join(sides)} cover")


def handloom_programs() -> tuple[tuple[str, str], ...]:
    """(case name, knitout) of every program handloom writes that the reference data holds."""
    return knitted_cases()[0]


@cache
def knitted_cases() -> tuple[tuple[tuple[str, str], ...], tuple[Rounding, ...]]:
    """The programs of :func:`handloom_programs`, and every rounding their knitting made near
    its flip point (``handloom.discrete.watch``): made once for both."""
    with watch() as found:
        programs = tuple(_handloom_programs())
    return programs, tuple(found)


def _handloom_programs() -> Iterator[tuple[str, str]]:
    for hand in PAPER_HANDS:
        assembly, shape, record = shaped_hand(hand)
        for knit in knit_covers(assembly, shape, record.sensors):
            for layer in LAYERS:
                yield f"paper-{hand}-{knit.file_stem(layer)}", knit.programs[layer]
    for i, (hand, cover) in enumerate(COVERS):
        knit = knit_coarse(hand, **cover)
        for layer in LAYERS:
            yield f"cover-{hand}-{knit.file_stem(layer)}", knit.programs[layer]
        if i == STITCH_NUMBER_COVER:
            knit = knit_coarse(hand, KnitSettings(stitch_number=7), **cover)
            for layer in LAYERS:
                yield f"cover-{hand}-{knit.file_stem(layer)}-stitch7", knit.programs[layer]
    for seed, sides, gauge in PROPERTY_COVERS:
        knit = property_cover(seed, sides, gauge)
        for layer in LAYERS:
            yield f"property-{knit.file_stem(layer)}", knit.programs[layer]


def random_programs() -> Iterator[tuple[str, str]]:
    for seed in RANDOM_KNITOUT_SEEDS:
        yield f"random-knitout-{seed}", random_knitout(seed)


def committed() -> list[str]:
    """The case names with reference data in the repository."""
    return sorted(p.name.removesuffix(".k.gz") for p in DATA.glob("*.k.gz"))


def read_case(name: str) -> tuple[str, bytes]:
    """A committed case's knitout and the DAT the reference back end wrote for it."""
    knitout = gzip.decompress((DATA / f"{name}.k.gz").read_bytes()).decode("utf-8")
    return knitout, gzip.decompress((DATA / f"{name}.dat.gz").read_bytes())
