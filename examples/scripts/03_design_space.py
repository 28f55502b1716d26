"""Size the design space exactly and set it beside the paper's numbers.

.venv/bin/python examples/scripts/03_design_space.py
"""

from __future__ import annotations

from handloom import reference_grammar
from handloom.grammar.design_space import count_design_space, finger_table


def main() -> None:
    grammar = reference_grammar()
    for segments, fingers in finger_table(grammar, 4):
        print(f"fingers of at most {segments} segments: {fingers:,}")
    print("the paper: about 10^8 fingers of at most three segments")
    for grid in (2, 3):
        result = count_design_space(grammar, grid=grid, max_fingers=6, max_segments=3)
        print(f"{grid} x {grid} palm: {result.palms:,} palms, {result.hands:.2e} hands")
    print("the paper: at least 10^49 hands on a 3 x 3 palm with up to six fingers")


if __name__ == "__main__":
    main()
