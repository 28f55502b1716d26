"""Parts too large for the printer, split into pieces that fit (``parts/palm_split.py``): which
parts to split, the split of a shaped design through its cage map, and the pins and glue the bill
of materials lists for the joints."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import trimesh

from handloom.make.bom import BomRow
from handloom.parts import solids
from handloom.parts.assembly import Assembly
from handloom.parts.checks import lay_flat
from handloom.parts.dimensions import Printer
from handloom.parts.palm_split import PartSplit, UnsplittablePart, split_part
from handloom.parts.print_parts import PartsResult, PrintPart, to_trimesh
from handloom.shape.control_points import Shape
from handloom.shape.deformed_parts import deform_solid


@dataclass(frozen=True)
class SplitOutcome:
    """The parts with every split part replaced by its pieces, the splits, and the parts that
    neither fit nor split (each a sentence naming the part and the printer)."""

    parts: PartsResult
    splits: tuple[PartSplit, ...]
    problems: tuple[str, ...]


def describe_printer(printer: Printer) -> str:
    x, y, z = printer.build_volume
    return f"the {printer.name} ({x:g} × {y:g} × {z:g} mm)"


def split_oversized(
    assembly: Assembly,
    rest: PartsResult,
    final: PartsResult,
    printer: Printer,
    shape: Shape | None,
) -> SplitOutcome:
    """Split every part of ``final`` that does not fit ``printer`` laid flat; ``rest`` holds the
    same parts before the shape (the same order), which is where the cuts are made. A part that
    fits is kept exactly as it is."""
    shaped = shape is not None and shape.moved(assembly)

    def mesh_of(solid: solids.Solid, names: tuple[str, ...]) -> trimesh.Trimesh:
        if not shaped:
            return to_trimesh(solid)
        assert shape is not None
        return deform_solid(solid, assembly, shape, names)[1]

    def fits(solid: solids.Solid, names: tuple[str, ...]) -> bool:
        return lay_flat(mesh_of(solid, names), printer) is not None

    parts: list[PrintPart] = []
    splits: list[PartSplit] = []
    problems: list[str] = []
    for part, at_rest in zip(final.parts, rest.parts, strict=True):
        if lay_flat(part.mesh(), printer) is not None:
            parts.append(part)
            continue
        try:
            split = split_part(assembly, at_rest, rest.routing, fits)
        except UnsplittablePart as error:
            problems.append(f"{error}; {describe_printer(printer)} is too small for it")
            parts.append(part)
            continue
        if shaped:
            assert shape is not None
            split = _through_shape(split, assembly, shape)
        splits.append(split)
        parts.extend(split.pieces)
    return SplitOutcome(replace(final, parts=tuple(parts)), tuple(splits), tuple(problems))


def _through_shape(split: PartSplit, assembly: Assembly, shape: Shape) -> PartSplit:
    """The pieces and pins of a split made at rest, through the shape's cage map."""
    pieces = []
    for piece in split.pieces:
        solid, surface = deform_solid(piece.solid, assembly, shape, piece.nodes)
        pieces.append(PrintPart(piece.name, solid, piece.nodes, surface))
    pins = tuple(
        replace(pin, solid=deform_solid(pin.solid, assembly, shape, pin.cells)[0])
        for pin in split.pins
    )
    return replace(split, pieces=tuple(pieces), pins=pins)


def split_rows(splits: tuple[PartSplit, ...]) -> list[BomRow]:
    """The dowel pins of every cut face, by size, and the glue that holds them."""
    by_size: dict[tuple[float, float], list[str]] = {}
    for split in splits:
        for pin in split.pins:
            by_size.setdefault((pin.diameter, pin.length), []).append(
                f"{pin.between[0]}|{pin.between[1]}"
            )
    rows = []
    for (diameter, length), joins in sorted(by_size.items()):
        counted = {j: joins.count(j) for j in dict.fromkeys(joins)}
        rows.append(
            BomRow(
                item=f"dowel pin ISO 2338 {diameter:g} m6 × {length:g} mm, steel",
                kind="pin",
                quantity=len(joins),
                length_mm=length,
                notes="joins the split pieces, glued into both: "
                + ", ".join(f"{n} at {j}" for j, n in counted.items()),
            )
        )
    if rows:
        faces = sum(len(s.faces) for s in splits)
        rows.append(
            BomRow(
                item="two-part epoxy, 5 minute",
                kind="adhesive",
                quantity=1,
                notes=f"a drop in each pin hole and a thin film on each of the {faces} cut faces",
            )
        )
    return rows


def split_report(splits: tuple[PartSplit, ...]) -> list[dict[str, object]]:
    """report.json's account of every split: the pieces and, per cut face, its pins."""
    return [
        {
            "part": s.part,
            "pieces": [{"name": p.name, "components": list(p.nodes)} for p in s.pieces],
            "faces": [
                {
                    "pieces": [a, b],
                    "cells": [ca, cb],
                    "pins": [
                        {
                            "centre_mm": [round(float(v), 3) for v in pin.centre],
                            "axis": [round(float(v), 6) for v in pin.axis],
                            "diameter_mm": pin.diameter,
                            "length_mm": pin.length,
                        }
                        for pin in s.pins
                        if pin.cells == (ca, cb)
                    ],
                }
                for a, b, ca, cb in s.faces
            ],
        }
        for s in splits
    ]


EXPLODE = 0.35  # an exploded picture moves each piece this share of its way from the centre


def exploded(split: PartSplit) -> list[tuple[trimesh.Trimesh, bool]]:
    """The pieces pulled apart from the part's centre, each pin between its two pieces:
    (mesh, is_pin) for a picture of how the pieces go together."""
    meshes = {p.name: p.mesh() for p in split.pieces}
    centre = np.mean([m.center_mass for m in meshes.values()], axis=0)
    offset = {name: EXPLODE * (m.center_mass - centre) for name, m in meshes.items()}
    out = []
    for name, mesh in meshes.items():
        mesh.apply_translation(offset[name])
        out.append((mesh, False))
    for pin in split.pins:
        mesh = to_trimesh(pin.solid)
        mesh.apply_translation((offset[pin.between[0]] + offset[pin.between[1]]) / 2)
        out.append((mesh, True))
    return out


def split_steps(splits: tuple[PartSplit, ...]) -> list[str]:
    """One assembly step per cut face: which pins go where, and the glue."""
    steps = []
    for split in splits:
        pieces = ", ".join(p.name for p in split.pieces)
        for a, b, cell_a, cell_b in split.faces:
            pins = [p for p in split.pins if p.cells == (cell_a, cell_b)]
            size = f"{pins[0].diameter:g} × {pins[0].length:g} mm" if pins else ""
            through = "at the seam" if split.part.startswith("segment-") else "of the bushing hole"
            steps.append(
                f"Join {a} and {b} ({split.part} is printed as {pieces}) at the face where "
                f"{cell_a} meets {cell_b}: put a drop of epoxy in each of the {len(pins)} holes "
                f"in {a}'s face, press a {size} dowel pin halfway into each, spread a thin film "
                f"on the face and push {b} on until the faces meet; wipe off what squeezes out "
                f"{through} and let it set before going on."
            )
    return steps


def piece_holding(splits: tuple[PartSplit, ...], part: str, node: str) -> str:
    """The piece of a split ``part`` that holds component ``node``, or ``part`` if not split."""
    for split in splits:
        if split.part == part:
            return next(p.name for p in split.pieces if node in p.nodes)
    return part
