"""Build a hand with the library: list what applies, apply rules, undo for free, save the file.

.venv/bin/python examples/scripts/01_build_a_hand.py [OUT.json]
"""

from __future__ import annotations

import sys
from pathlib import Path

from handloom import (
    RuleNotApplicable,
    Step,
    applicable_steps,
    apply_step,
    empty_design,
    reference_grammar,
)
from handloom.design_file import save_design


def main() -> None:
    design = empty_design(reference_grammar())
    print("applies first:", ", ".join(a.step.describe() for a in applicable_steps(design)))

    for step in (
        Step(rule="Rp1", at="W0", side="up"),  # a connector above the wrist: C1
        Step(rule="Rp4", at="C1", side="up"),  # an adduction knuckle above it: k2
        Step(rule="Rp7", at="C1"),  # the connector is finished
        Step(rule="Rf3", at="k2"),  # a finger body on the knuckle: B3
    ):
        design, change = apply_step(design, step)
        print(f"{step.describe():28} added {[design.nodes[i].name for i in change.added]}")

    # A design never changes: keep the old one and trying something is free to take back.
    before = design
    try:
        apply_step(design, Step(rule="Rf7", at="B3", turn=45))
    except RuleNotApplicable as error:
        print("refused:", error)
    design, _ = apply_step(design, Step(rule="Rf7", at="B3", turn=0))
    design, _ = apply_step(design, Step(rule="Rf4", at="B5"))
    design, _ = apply_step(design, Step(rule="Rf2", at="P"))
    print("before:", before.key())
    print("after: ", design.key(), "complete" if design.complete else "open")

    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("build/first_hand.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    save_design(out, design)
    print("wrote", out)


if __name__ == "__main__":
    main()
