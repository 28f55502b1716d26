"""Helpers for the geometry tests: build and check a design's parts."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from handloom.grammar.design import Design
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.assembly import Assembly, assemble
from handloom.parts.cable_checks import blocked_cables
from handloom.parts.checks import PartReport, check_part, intersections
from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
from handloom.parts.print_parts import PartsResult, print_parts


@dataclass(frozen=True)
class Checked:
    assembly: Assembly
    parts: PartsResult
    reports: tuple[PartReport, ...]
    overlaps: tuple[tuple[str, str, float], ...]
    blocked: tuple[tuple[str, str, str, float], ...]

    def problems(self) -> list[str]:
        found = [f"{r.name}: {p}" for r in self.reports for p in r.problems]
        found += [f"overlap {a} / {b}: {v:.3g} mm³" for a, b, v in self.overlaps]
        found += [f"{j} {s} cable blocked by {p}" for j, s, p, _ in self.blocked]
        return found


def check_design(design: Design) -> Checked:
    assembly = assemble(design)
    parts = print_parts(assembly)
    printer = PRINTERS[DEFAULT_PRINTER]
    reports = tuple(check_part(p.name, p.solid, p.mesh(), printer) for p in parts.parts)
    solids = {p.name: p.solid for p in parts.parts} | {
        f"pin {q.joint}": q.solid for q in parts.pins
    }
    return Checked(
        assembly,
        parts,
        reports,
        tuple(intersections(solids)),
        tuple(blocked_cables(parts.routing.cables, solids)),
    )


@cache
def checked_paper_hand(name: str) -> Checked:
    return check_design(PAPER_HANDS[name].design())
