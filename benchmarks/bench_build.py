"""Benchmark the build of each paper hand: stage times and triangle counts; prints JSON.

For each paper hand: assembling (placement, shared cage vertices, cable routing), fusing the
printed parts, checking them (walls, fit, overlaps, cable ways), and the whole ``build`` with
pictures; the triangle count of the printed parts. Each time is the median of ``REPEATS`` runs.

    .venv/bin/python benchmarks/bench_build.py
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from handloom.make.build import build
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.cable_checks import blocked_cables
from handloom.parts.cables import route_cables
from handloom.parts.checks import check_part, intersections
from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
from handloom.parts.print_parts import print_parts
from timing import median_seconds

REPEATS = 3


def fuse(assembly: Assembly) -> int:
    """Fuse the parts; manifold3d evaluates lazily, so ask for the triangles to time the work."""
    return sum(p.solid.num_tri() for p in print_parts(assembly).parts)


def bench_hand(name: str) -> dict[str, object]:
    design = PAPER_HANDS[name].design()
    assembly = assemble(design)
    parts = print_parts(assembly)
    printer = PRINTERS[DEFAULT_PRINTER]
    meshes = [p.mesh() for p in parts.parts]
    solids = {p.name: p.solid for p in parts.parts} | {q.joint: q.solid for q in parts.pins}

    def check() -> None:
        for part, mesh in zip(parts.parts, meshes, strict=True):
            check_part(part.name, part.solid, mesh, printer)
        intersections(solids)
        blocked_cables(parts.routing.cables, solids)

    with tempfile.TemporaryDirectory() as folder:
        whole = round(median_seconds(lambda: build(design, Path(folder), title=name), REPEATS), 4)
    return {
        "components": len(assembly.placed),
        "parts": len(parts.parts),
        "pins": len(parts.pins),
        "triangles": sum(len(m.faces) for m in meshes),
        "triangles_per_part": {
            p.name: len(m.faces) for p, m in zip(parts.parts, meshes, strict=True)
        },
        "assemble_and_route_s": round(
            median_seconds(lambda: route_cables(assemble(design)), REPEATS), 4
        ),
        "fuse_parts_s": round(median_seconds(lambda: fuse(assembly), REPEATS), 4),
        "check_parts_s": round(median_seconds(check, REPEATS), 4),
        "build_with_pictures_s": whole,
    }


def main() -> None:
    print(json.dumps({name: bench_hand(name) for name in PAPER_HANDS}, indent=2))


if __name__ == "__main__":
    main()
