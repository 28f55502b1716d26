"""What a build made: the fabrication package's parts, checks, bill of materials and knitting,
as plain data that the writers of its files (the assembly sheet, the report) read."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from handloom.files import check_replaceable_folder
from handloom.knit.programs import CoverKnit
from handloom.knit.virtual_machine import MachineRun
from handloom.make.bom import BomRow
from handloom.make.motor_box import MotorBox
from handloom.make.slicer import SliceEstimate
from handloom.parts.assembly import Assembly
from handloom.parts.checks import PartReport
from handloom.parts.palm_split import PartSplit
from handloom.parts.print_parts import PartsResult

Progress = Callable[[str, int, int], None]  # (what, done, total)

PACKAGE_MARK = "report.json"  # every package has it at its top, written by every build


def check_package_folder(folder: Path, design: Path | None = None) -> None:
    """Refuse, before anything is built, a folder a build must not replace (see
    :func:`~handloom.files.check_replaceable_folder`)."""
    check_replaceable_folder(folder, PACKAGE_MARK, "package", design)


@dataclass(frozen=True)
class SimulatedMotor:
    """What the simulation says of one motor, for the builder: the cable it winds in, the turn
    that closes its joint (open loop, from the routed geometry) and where the joint got to."""

    joint: str
    cable: str  # the side a positive turn winds in: flexor, extensor, positive, negative
    turn: float  # rad: the motor angle that asks the joint to its closing end
    target: float  # rad: that end of the joint's free range
    reached: float  # rad: the joint's angle in simulation, all motors closed together


@dataclass(frozen=True)
class SimulationSection:
    """The assembly sheet's part about the hand in simulation (written by the sim stage)."""

    summary: str
    pictures: tuple[tuple[str, str], ...] = ()  # (file relative to the build, caption)
    motors: tuple[SimulatedMotor, ...] = ()


@dataclass(frozen=True)
class BuildResult:
    directory: Path
    assembly: Assembly
    parts: PartsResult
    reports: tuple[PartReport, ...]
    overlaps: tuple[tuple[str, str, float], ...]
    blocked: tuple[tuple[str, str, str, float], ...]
    collisions: tuple[tuple[str, str, float], ...]
    free_ranges: dict[str, tuple[float, float]]
    bom: tuple[BomRow, ...]
    slices: dict[str, SliceEstimate]
    knitting: tuple[CoverKnit, ...] = ()
    knit_problems: tuple[str, ...] = ()
    machine_runs: dict[str, dict[str, MachineRun]] = field(default_factory=dict)
    splits: tuple[PartSplit, ...] = ()  # parts too large for the printer, printed in pieces
    split_problems: tuple[str, ...] = ()  # parts too large that no split makes fit
    box: MotorBox | None = None  # the motor box, unless the build left it out
    box_reports: tuple[PartReport, ...] = ()  # the box's printed parts' checks
    box_problems: tuple[str, ...] = ()  # servos that hit, cables bent or blocked in the box

    def design_counts(self) -> str:
        counts = self.assembly.design.counts()
        return ", ".join(f"{n} × {s}" for s, n in counts.items())

    @property
    def warnings(self) -> list[str]:
        """What builds but works less than designed: joints that cannot turn their full range."""
        found = []
        for joint in self.assembly.joints:
            free = self.free_ranges.get(joint.node, joint.range)
            if tuple(free) != tuple(joint.range):
                found.append(
                    f"joint {joint.node} turns only {free[0]:g}° to {free[1]:g}° of its "
                    f"{joint.range[0]:g}° to {joint.range[1]:g}° before its parts hit others"
                )
        return found

    @property
    def problems(self) -> list[str]:
        found = [
            f"components {a} and {b} collide ({v:.0f} mm³ of their cages overlap)"
            for a, b, v in self.collisions
        ]
        found += [f"part {r.name}: {p}" for r in self.reports for p in r.problems]
        found += [f"motor box part {r.name}: {p}" for r in self.box_reports for p in r.problems]
        found += list(self.box_problems)
        found += list(self.split_problems)
        found += [f"parts {a} and {b} overlap by {v:.3g} mm³" for a, b, v in self.overlaps]
        found += [
            f"the {side} cable of {joint} runs through {part} ({v:.3g} mm³)"
            for joint, side, part, v in self.blocked
        ]
        found += list(self.knit_problems)
        return found
