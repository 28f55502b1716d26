"""From a design to printed parts with the library: assemble, route cables, fuse, check, write.

.venv/bin/python examples/scripts/04_printable_parts.py [OUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from handloom.make.build import build
from handloom.paper.hands import PAPER_HANDS
from handloom.parts.assembly import assemble
from handloom.parts.checks import check_part
from handloom.parts.dimensions import DEFAULT_PRINTER, PRINTERS
from handloom.parts.print_parts import print_parts


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "scissors")
    design = PAPER_HANDS["scissors"].design()

    # The stages one by one: each is a plain function over plain data.
    assembly = assemble(design)
    print(f"{len(assembly.placed)} components, {len(assembly.cage.points)} shared cage points")
    for joint in assembly.joints:
        print(f"  joint {joint.node}: {joint.type}, {joint.parent} → {joint.child}")
    parts = print_parts(assembly)
    for cable in parts.routing.cables[:2]:
        print(
            f"  cable {cable.joint} {cable.side}: {cable.length:.0f} mm, "
            f"through {len(cable.nodes)} parts"
        )
    printer = PRINTERS[DEFAULT_PRINTER]
    for part in parts.parts:
        report = check_part(part.name, part.solid, part.mesh(), printer)
        status = "ok" if not report.problems else "; ".join(report.problems)
        print(
            f"  {part.name}: {report.volume / 1000:.1f} cm³, "
            f"walls ≥ {report.min_wall:.2f} mm, {status}"
        )

    # Or all of it, with files, as `handloom build` does.
    result = build(design, out, title="scissors", pictures=False)
    print(f"wrote {len(result.parts.parts)} parts to {out}/parts; problems: {len(result.problems)}")


if __name__ == "__main__":
    main()
