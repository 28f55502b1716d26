"""Benchmark the Studio's server side; prints JSON.

On the largest paper hand (the water bottle: 24 components), over 50 events each, the time from
an event reaching the server to the scene update being sent (no browser: viser queues the
messages), p50 and p95 in ms:

* a rule: the bottle's last finger rule applied from the panel (then undone, not timed);
* a drag: one cage control point of a fingertip moved by 0.2 mm (joints settled, every shape
  check run, the touched parts redrawn).

Side by side in the same run: redrawing every component from the cache, for scale.

    .venv/bin/python benchmarks/bench_studio.py
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import numpy as np

from handloom.derivation import derive
from handloom.design import with_locks
from handloom.design_file import load_design
from handloom.shape import Edit
from handloom.studio_server import Studio
from handloom.studio_state import Snapshot, StudioState

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EVENTS = 50


def _percentiles(times: list[float]) -> dict[str, float]:
    ms = sorted(1000 * t for t in times)
    return {"p50_ms": round(statistics.median(ms), 2), "p95_ms": round(ms[int(0.95 * len(ms))], 2)}


def main() -> None:
    design, _ = load_design(EXAMPLES / "water_bottle.json")
    last = design.steps[-2]  # the last finger rule (the final step closes the palm)
    prefix = with_locks(derive(design.grammar, design.steps[:-2]), design.locked)
    state = StudioState(Snapshot(prefix))
    studio = Studio(state, port=18700)
    try:
        rule_times = []
        for _ in range(EVENTS):
            start = time.perf_counter()
            studio.select(last.at)
            studio.rule_choice.value = last.describe()  # type: ignore[misc]
            studio._do(studio._apply)
            rule_times.append(time.perf_counter() - start)
            state.undo()
        studio.state.reopen(EXAMPLES / "water_bottle.json")
        assembly = studio.state.assembly
        tip = assembly.design.node("s23").id
        vertex = int(assembly.cage.index[tip][-1])
        drag_times = []
        for i in range(EVENTS):
            target = studio.state.shape.points[vertex] + np.array([0.2 * (-1) ** i, 0.0, 0.0])
            start = time.perf_counter()
            update = studio.state.edit_shape(Edit(op="move", vertex=vertex, to=tuple(target)))
            drag_times.append(time.perf_counter() - start)
            assert update.nodes
        redraw_times = []
        for _ in range(10):
            start = time.perf_counter()
            studio.redraw()
            redraw_times.append(time.perf_counter() - start)
    finally:
        studio.stop()
    print(json.dumps({
        "hand": "water_bottle",
        "rule_event": _percentiles(rule_times),
        "drag_event": _percentiles(drag_times),
        "redraw_everything": _percentiles(redraw_times),
        "aims_ms": {"rule_p95": 50, "drag_p95": 30},
    }, indent=2))  # fmt: skip


if __name__ == "__main__":
    main()
