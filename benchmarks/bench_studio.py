"""Benchmark the Studio's server side; prints JSON.

On the largest paper hand (the water bottle: 24 components), over 50 events each, the time from
an event reaching the server to the scene update being sent (no browser: viser queues the
messages), p50 and p95 in ms, through the same handlers the browser's events call:

* select: a click on a part, then on another (its rule applications listed, the first one
  previewed, its cage and handles drawn);
* preview: another rule application chosen in the list (worked out, drawn see-through);
* rule: *Apply rule* after its preview (the bottle's last finger rule; then undone, not timed);
* rule without preview: the same rule applied with nothing worked out before;
* drag: one cage control point of a fingertip moved by 0.2 mm, as one drag (joints settled,
  the shape checks run on what moved, the touched parts redrawn, the handle put where the
  point went);
* slider: the fingertip lengthened, as one slider gesture;
* stitch click: a stitch of the shown cover clicked on, then off, then the next one (checked as
  a build checks it, the cover and its flat pattern redrawn).

Side by side in the same run: redrawing every component from the cache, for scale.

    .venv/bin/python benchmarks/bench_studio.py
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from handloom.design_file import load_design
from handloom.grammar.derivation import derive
from handloom.grammar.design import with_locks
from handloom.studio.scene import SCALE
from handloom.studio.server import Studio
from handloom.studio.state import Snapshot, StudioState

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EVENTS = 50


def _percentiles(times: list[float]) -> dict[str, float]:
    ms = sorted(1000 * t for t in times)
    return {"p50_ms": round(statistics.median(ms), 2), "p95_ms": round(ms[int(0.95 * len(ms))], 2)}


def _timed(
    event: Callable[[int], object], after: Callable[[], object] | None = None
) -> list[float]:
    times = []
    for i in range(EVENTS):
        start = time.perf_counter()
        event(i)
        times.append(time.perf_counter() - start)
        if after is not None:
            after()
    return times


def main() -> None:
    design, _ = load_design(EXAMPLES / "water_bottle.json")
    last = design.steps[-2]  # the last finger rule (the final step closes the palm)
    prefix = with_locks(derive(design.grammar, design.steps[:-2]), design.locked)
    state = StudioState(Snapshot(prefix))
    made = Studio(state, port=18700)
    studio = made.headless_view()  # its panels, driven without a browser
    grammar = studio.grammar
    try:
        other_part = next(n.name for n in prefix.nodes.values() if n.name != last.at)

        def click(i: int) -> None:  # a part, then another: nothing is reused
            studio.do(lambda: studio.select(other_part if i % 2 else last.at))

        select_times = _timed(click)
        studio.do(lambda: studio.select(last.at))
        other = next(step for step in grammar.steps.values() if step != last)

        def choose(i: int) -> None:
            grammar.choose(other if i % 2 else last)

        preview_times = _timed(choose)

        def apply(i: int) -> None:
            assert studio.do(grammar.apply), studio.message.content

        def prepare() -> None:
            grammar.choose(last)

        def undo_and_prepare() -> None:
            state.undo()
            prepare()

        def undo_and_forget() -> None:
            state.undo()
            state._preview = None  # the undone document is the one previewed: forget it

        prepare()
        rule_times = _timed(apply, after=undo_and_prepare)
        state._preview = None
        cold_times = _timed(lambda i: state.apply(last), after=undo_and_forget)
        studio.state.reopen(EXAMPLES / "water_bottle.json")
        studio.do(lambda: studio.select("s23"))
        tip = studio.state.assembly.design.node("s23").id
        vertex = int(studio.state.assembly.cage.index[tip][-1])
        start_at = studio.state.shape.points[vertex].copy()

        def drag(i: int) -> None:
            studio.shape.drag(vertex, start_at + np.array([0.2 * (i % 2 + 1), 0.0, 0.0]))
            assert "Refused" not in studio.message.content, studio.message.content

        drag_times = _timed(drag)
        studio.state.finish_live_edit()
        slider = studio.shape.sliders["lengthen"]

        def slide(i: int) -> None:
            slider.value = 1.0 + 0.01 * (i % 10 + 1)  # type: ignore[misc]
            assert "Refused" not in studio.message.content, studio.message.content

        slider_times = _timed(slide)
        touch = studio.touch
        studio.do(touch.show_cover)
        assert touch.shown is not None
        knit = touch.shown[0]
        middle = len(knit.mesh.courses) // 2
        palmar = [s for s in knit.mesh.stitches if s.side == "palmar" and s.kind == "knit"]
        inner = sorted(s.needle for s in palmar)
        low, high = inner[len(inner) // 4], inner[3 * len(inner) // 4]
        plain = [s for s in palmar if abs(s.course - middle) <= 6 and low <= s.needle <= high]
        chosen = [plain[k * len(plain) // (EVENTS // 2)] for k in range(EVENTS // 2)]

        def click_stitch(i: int) -> None:  # one stitch on, then off; then the next one
            stitch = chosen[i // 2]
            origin = (stitch.position + 20 * stitch.normal) * SCALE
            assert studio.do(lambda: touch.toggle_at(origin, -stitch.normal)), (
                studio.message.content
            )

        toggle_times = _timed(click_stitch)
        redraw_times = []
        for _ in range(10):
            made.parts.clear()  # forget what was sent: everything is sent again
            start = time.perf_counter()
            made.redraw()
            redraw_times.append(time.perf_counter() - start)
    finally:
        made.stop()
    print(json.dumps({
        "hand": "water_bottle",
        "select_event": _percentiles(select_times),
        "preview_event": _percentiles(preview_times),
        "rule_event": _percentiles(rule_times),
        "rule_event_without_preview": _percentiles(cold_times),
        "drag_event": _percentiles(drag_times),
        "slider_event": _percentiles(slider_times),
        "stitch_click_event": _percentiles(toggle_times),
        "redraw_everything": _percentiles(redraw_times),
        "aims_ms": {"rule_p95": 50, "drag_p95": 30},
    }, indent=2))  # fmt: skip


if __name__ == "__main__":
    main()
