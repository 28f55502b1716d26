"""Run a knitout program on the virtual SWG091N2 and read back what it knitted.

``knitout-interpreter`` executes the program on ``virtual-knitting-machine``: a state error (a
hook used wrongly, a needle blocked, racking out of range) raises; softer problems (a knit on an
empty needle, a float longer than the machine allows, too many loops on a needle) are warnings,
which :func:`run_on_machine` turns into errors. The knit graph it builds is then read for the
yarn's loops: how many were made, how many came from none (cast-on, increases), how many were
pulled through two or more (decreases, bind-off), and which have nothing pulled through them
(a live loop that would run; only the knotted tail may).
"""

from __future__ import annotations

import sys
import tempfile
import threading
import typing
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from handloom.errors import HandloomError


class KnittingProgramError(HandloomError):
    """The virtual machine refused a program: the message names the program and the reason."""


@dataclass(frozen=True)
class MachineRun:
    """What the machine made with the yarn (carrier 1) and with each other carrier."""

    yarn_loops: int
    from_nothing: int  # loops pulled through no yarn loop: cast-on tucks and increase tucks
    merged: int  # loops pulled through two or more yarn loops: decreases and bind-off
    unsecured: int  # loops nothing is pulled through: only the knotted tail end should be
    left_on_needles: int  # loops still held when the program ends
    loops_by_carrier: dict[int, int]


_LISTED = getattr(typing, "_get_protocol_attrs", None)  # typing's own, kept to put back
_LISTED_LOCK = threading.Lock()
_listed_runs = 0  # machine runs under way with the protocols' members listed once


@contextmanager
def _protocol_members_listed_once() -> Iterator[None]:
    """While the machine runs: Python 3.11 lists a runtime-checkable protocol's members anew at
    every ``isinstance`` against it (3.12 lists them once, when the class is made); the machine
    checks its needles and carriers so tens of thousands of times a program, two thirds of its
    run. Here each protocol's members are listed once, as 3.12 does (the checks' answers are the
    same), and typing's own function is put back when the last run under way ends."""
    global _listed_runs
    if sys.version_info >= (3, 12) or _LISTED is None:
        yield
        return
    listed = _LISTED
    members_by_class: dict[type, frozenset[str]] = {}

    def listed_once(cls: type) -> frozenset[str]:
        if cls not in members_by_class:
            members_by_class[cls] = frozenset(listed(cls))
        return members_by_class[cls]

    with _LISTED_LOCK:
        if _listed_runs == 0:
            typing._get_protocol_attrs = listed_once  # type: ignore[attr-defined]
        _listed_runs += 1
    try:
        yield
    finally:
        with _LISTED_LOCK:
            _listed_runs -= 1
            if _listed_runs == 0:
                typing._get_protocol_attrs = _LISTED  # type: ignore[attr-defined]


def run_on_machine(program: str, name: str = "program.k") -> MachineRun:
    from knitout_interpreter.run_knitout import run_knitout

    with _protocol_members_listed_once(), tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / Path(name).name
        path.write_text(_without_extensions(program), encoding="utf-8")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                _, machine, graph = run_knitout(str(path))
        except Exception as error:  # the interpreter's errors and warnings share no base class
            reason = str(error).strip().replace("\n", " ")
            raise KnittingProgramError(
                f"{name}: the virtual machine refused it: {reason}"
            ) from error
    return _read_graph(machine, graph)


def _without_extensions(program: str) -> str:
    """The program with its SWG extensions (``x-stitch-number`` …) made comments: they set the
    machine's stitch and speed numbers, not what it knits, and the interpreter does not know them.
    Line numbers stay the same, so its messages still point at the right line."""
    lines = program.split("\n")
    return "\n".join(f";{line}" if line.lstrip().startswith("x-") else line for line in lines)


def _carrier(loop: Any) -> int:
    return int(loop.yarn.carrier.carrier_id)


def _read_graph(machine: Any, graph: Any) -> MachineRun:
    by_carrier: dict[int, int] = {}
    yarn_loops = from_nothing = merged = unsecured = 0
    for loop in graph:
        carrier = _carrier(loop)
        by_carrier[carrier] = by_carrier.get(carrier, 0) + 1
        if carrier != 1:
            continue
        yarn_loops += 1
        parents = [p for p in graph.predecessors(loop) if _carrier(p) == 1]
        if not parents:
            from_nothing += 1
        elif len(parents) >= 2:
            merged += 1
        if not any(_carrier(c) == 1 for c in graph.successors(loop)):
            unsecured += 1
    held = sum(len(n.held_loops) for bed in (machine.front_bed, machine.back_bed)
               for n in bed.loop_holding_needles)  # fmt: skip
    return MachineRun(yarn_loops, from_nothing, merged, unsecured, held, by_carrier)
