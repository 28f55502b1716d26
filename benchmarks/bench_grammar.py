"""Benchmark the grammar engine and the design-space count; prints JSON.

For each paper hand, over every intermediate design of its derivation: the time to list the
applicable rules and the time to apply the next rule (median of repeats, then mean over the
derivation), next to the time of copying the design's node table, measured in the same run, as a
yardstick. Also the count for a 3 x 3 palm and six fingers, as a library call and as the
``handloom count`` command (start-up included).

    .venv/bin/python benchmarks/bench_grammar.py
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
from functools import partial
from pathlib import Path

from handloom.grammar.derivation import applicable_steps, apply_step, derive
from handloom.grammar.design_space import count_design_space
from handloom.grammar.rules import reference_grammar
from handloom.paper.hands import PAPER_HANDS
from timing import median_seconds


def bench_hand(name: str, repeats: int = 21) -> dict[str, float | int]:
    grammar = reference_grammar()
    steps = PAPER_HANDS[name].design().steps
    list_times, apply_times, copy_times = [], [], []
    design = derive(grammar, ())
    for step in steps:
        list_times.append(median_seconds(partial(applicable_steps, design), repeats))
        apply_times.append(median_seconds(partial(apply_step, design, step), repeats))
        copy_times.append(median_seconds(partial(dict, design.nodes), repeats))
        design, _ = apply_step(design, step)
    list_ms = statistics.mean(list_times) * 1e3
    apply_ms = statistics.mean(apply_times) * 1e3
    copy_ms = statistics.mean(copy_times) * 1e3
    return {
        "steps": len(steps),
        "list_applicable_ms": round(list_ms, 4),
        "list_applicable_max_ms": round(max(list_times) * 1e3, 4),
        "apply_rule_ms": round(apply_ms, 4),
        "apply_rule_max_ms": round(max(apply_times) * 1e3, 4),
        "copy_node_table_ms": round(copy_ms, 5),
        "apply_over_copy": round(apply_ms / copy_ms, 1),
    }


def main() -> None:
    grammar = reference_grammar()
    result: dict[str, object] = {name: bench_hand(name) for name in PAPER_HANDS}
    count_s = median_seconds(lambda: count_design_space(grammar, grid=3, max_fingers=6), 3)
    result["count_3x3_6_fingers_s"] = round(count_s, 3)
    command = [
        str(Path(sys.executable).parent / "handloom"),
        "count",
        "--grid",
        "3",
        "--fingers",
        "6",
    ]
    cli_s = median_seconds(lambda: subprocess.run(command, check=True, capture_output=True), 3)
    result["handloom_count_command_s"] = round(cli_s, 3)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
