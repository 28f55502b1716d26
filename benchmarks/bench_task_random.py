"""Every task on random sensorised designs: how far below the paper's hands they score.

N random designs (``handloom random --seed S --size 12 --sensors``, seeds 1…N: a cover on every
finger, a 3 × 2 grid of palmar sensing points each) are each built into a simulation and run on
every task, TRIALS seeded trials a task (seeds 0…TRIALS-1). A design that cannot be covered or
cannot be built into a simulation is counted and named, not dropped. Per task it reports the
designs refused as unfit before any physics (and why), the trials run, and the successes; prints
JSON (docs/tasks.md's "Random designs" table is made from it).

    .venv/bin/python benchmarks/bench_task_random.py             # 20 designs, 2 trials each
    .venv/bin/python benchmarks/bench_task_random.py 5 2         # 5 designs, 2 trials each
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

from handloom.design_file import save_design
from handloom.grammar.random_derivation import random_design
from handloom.grammar.rules import REFERENCE_GRAMMAR, load_grammar
from handloom.knit.finger_covers import cover_every_finger
from handloom.parts.assembly import assemble
from handloom.parts.fitting_steps import collision_of
from handloom.tasks.hand_model import HandFiles, hand_files
from handloom.tasks.registry import tasks
from handloom.tasks.trial import TrialResult, run_trial

SIZE = 12  # as docs/tasks.md's wing-screw section drew its random designs
UNFIT = "unfit hand: "


def sensorised_hand(seed: int, folder: Path) -> tuple[HandFiles, str]:
    """Random design ``seed``, covered on every finger, built into a simulation in ``folder``;
    and a one-line description of it."""
    design = random_design(load_grammar(REFERENCE_GRAMMAR), seed, size=SIZE, veto=collision_of)
    sensors = cover_every_finger(assemble(design))
    path = folder / f"random-{seed}.json"
    save_design(path, design, REFERENCE_GRAMMAR, None, sensors)
    hand = hand_files(path, folder / f"random-{seed}")
    chains = ", ".join(f"{c.start}-{c.end}" for c in sensors.covers)
    return hand, f"{len(design.nodes)} parts, {len(sensors.covers)} covered finger(s) ({chains})"


def _task_row(name: str, results: dict[str, list[TrialResult]]) -> dict[str, object]:
    refused: Counter[str] = Counter()
    failures: Counter[str] = Counter()
    ran = successes = 0
    simulated = wall = 0.0
    verdicts: dict[str, list[str]] = {}
    for design, trials in results.items():
        first = trials[0]
        if first.verdict.why.startswith(UNFIT):  # turned away before the physics
            refused[first.verdict.why.removeprefix(UNFIT)] += 1
            continue
        for r in trials:
            ran += 1
            successes += r.verdict.success
            simulated += r.simulated_s
            wall += r.wall_s + r.setup_s
            if not r.verdict.success:
                failures[r.verdict.why.split(";")[0]] += 1
            verdicts.setdefault(design, []).append(r.verdict.why)
    return {
        "task": name,
        "designs": len(results),
        "refused": sum(refused.values()),
        "refused_why": dict(refused.most_common()),
        "trials_run": ran,
        "successes": successes,
        "failures": dict(failures.most_common()),
        "simulated_s": round(simulated, 1),
        "wall_s": round(wall, 1),
        "verdicts": verdicts,  # every trial run, in full, by design
    }


def main(designs: int, trials: int) -> dict[str, object]:
    folder = Path(tempfile.mkdtemp(prefix="bench-task-random-"))
    started = time.perf_counter()
    known = tasks()
    results: dict[str, dict[str, list[TrialResult]]] = {name: {} for name in known}
    built, unbuilt = {}, {}
    for seed in range(1, designs + 1):
        try:
            hand, about = sensorised_hand(seed, folder)
        except Exception as error:  # counted and named: a design that fails is a finding
            unbuilt[f"random-{seed}"] = f"{type(error).__name__}: {error}"
            continue
        built[hand.name] = about
        for name, task in known.items():
            results[name][hand.name] = [run_trial(task, hand, k) for k in range(trials)]
    return {
        "designs": designs,
        "size": SIZE,
        "trials_per_design": trials,
        "built": built,
        "not_built": unbuilt,
        "tasks": [_task_row(name, by_design) for name, by_design in results.items()],
        "run_s": round(time.perf_counter() - started, 1),
    }


if __name__ == "__main__":
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    per_design = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    print(json.dumps(main(count, per_design), indent=2))
