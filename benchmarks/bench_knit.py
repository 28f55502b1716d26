"""Benchmark the knitting stage; prints JSON.

For each paper hand (its shipped file: the paper's shape and sensors), measured side by side in
one run (median of repeats): generating all its knitting files (every cover unfolded, its stitch
mesh, sensing matrix, both layers' knitout and DAT, the pattern SVG and the sensor map), and
running every program on the virtual knitting machine, with the ratio of the two. Stitch and
pass counts say how much work each hand is.

    .venv/bin/python benchmarks/bench_knit.py
"""

from __future__ import annotations

import json
from pathlib import Path

from handloom.design_file import load_design
from handloom.knit.carriage_passes import passes
from handloom.knit.pattern_svg import pattern_svg
from handloom.knit.programs import LAYERS, CoverKnit, check_on_machine, knit_covers
from handloom.knit.sensor_map import sensor_map
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record
from timing import median_seconds

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
REPEATS = 5


def _measure(name: str) -> dict[str, object]:
    design, record = load_design(EXAMPLES / f"{name}.json")
    assembly = assemble(design)
    shape = shape_from_record(assembly, record.shape, name)
    sensors = record.sensors
    assert sensors is not None

    def generate() -> list[CoverKnit]:
        covers = knit_covers(assembly, shape, sensors)
        for knit in covers:
            pattern_svg(knit)
        sensor_map(assembly, covers, sensors.readout, shape)
        return covers

    covers = generate()
    generating = median_seconds(generate, REPEATS)
    validating = median_seconds(lambda: [check_on_machine(k) for k in covers], 1)
    return {
        "hand": name,
        "covers": len(covers),
        "stitches_per_layer": sum(k.mesh.loop_count for k in covers),
        "passes": sum(len(passes(k.programs[layer])) for k in covers for layer in LAYERS),
        "generate_all_knitting_files_s": round(generating, 3),
        "run_all_on_virtual_machine_s": round(validating, 3),
        "machine_over_generate": round(validating / generating, 1),
    }


def main() -> None:
    hands = ("egg", "wing_screw", "water_bottle", "scissors")
    print(json.dumps({"knitting": [_measure(name) for name in hands]}, indent=2))


if __name__ == "__main__":
    main()
