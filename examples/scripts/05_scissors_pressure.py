"""What the scissors hand's thumb reads in each phase of the scissors task, over seeded trials:
the numbers the machine's ``held`` and ``cut`` thresholds are set from (docs/tasks.md).

Each trial runs the shipped machine with its cut threshold out of reach (1023, the read-out's
full scale), so each cut goes on until the thumb has flexed fully or 5 s have passed, and the
reading is seen over the whole of it: while the blades cut paper, once they have closed on it,
and while they press on the acrylic.

.venv/bin/python examples/scripts/05_scissors_pressure.py [DESIGN_OR_BUILD] [TRIALS]
"""

from __future__ import annotations

import dataclasses
import re
import sys
from collections import defaultdict
from pathlib import Path

import mujoco
import numpy as np

from handloom.tasks.hand_model import HandFiles, hand_files
from handloom.tasks.machine import Machine, parse_machine, shipped_machine_text
from handloom.tasks.registry import task
from handloom.tasks.scene import HandInfo, Ranges, Scene
from handloom.tasks.trial import TrialResult, run_trial

CARRIED = ("lift", "open", "to_paper", "forward_paper", "paper_done", "to_acrylic",
           "forward_acrylic")  # fmt: skip


def open_ended_machine() -> str:
    """The shipped machine, its cuts ended by time or a fully flexed thumb, not the threshold."""
    text = re.sub(r"(?m)^cut = [\d.]+", "cut = 1023.0", shipped_machine_text("scissors"))
    for state, done in (("cut_paper", "paper_done"), ("cut_acrylic", "acrylic_done")):
        head = text.index(f"[states.{state}]")
        tail = text.index("[states.", head + 1)
        block = text[head:tail].replace('to = "fail"', f'to = "{done}"')
        text = text[:head] + block + text[tail:]
    return text


def one_trial(hand: HandFiles, seed: int, machine: Machine
              ) -> tuple[TrialResult, list[tuple[bool, bool, bool]]]:  # fmt: skip
    """A trial, and per frame: the paper between the blades, the paper cut through, the acrylic
    met by the blade."""
    scissors = task("scissors")
    scenes: list[Scene] = []

    def build(spec: mujoco.MjSpec, info: HandInfo, rng: np.random.Generator,
              ranges: Ranges | None = None) -> Scene:  # fmt: skip
        scenes.append(scissors.build(spec, info, rng, ranges))
        return scenes[-1]

    cuts: list[tuple[bool, bool, bool]] = []

    def watch(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        cut = scenes[0].monitor.cut  # type: ignore[union-attr]
        cuts.append((cut.paper.engaged, cut.paper.through, cut.acrylic.peak_force > 0))

    result = run_trial(dataclasses.replace(scissors, build=build), hand, seed, machine=machine,
                       watch=watch)  # fmt: skip
    return result, cuts


def main() -> None:
    design = Path(sys.argv[1] if len(sys.argv) > 1 else "examples/scissors.json")
    trials = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    hand = hand_files(design)
    machine = parse_machine(open_ended_machine(), "open-ended scissors machine")
    phases: dict[str, list[float]] = defaultdict(list)
    peaks: dict[str, list[float]] = defaultdict(list)  # each trial's highest, per phase
    for seed in range(trials):
        result, cuts = one_trial(hand, seed, machine)
        trial: dict[str, list[float]] = defaultdict(list)
        # A frame is read in the state it is read in; a transition it causes comes after it.
        read_in = [result.ticks[0].state] + [t.state for t in result.ticks[:-1]]
        for tick, state, (engaged, through, met) in zip(result.ticks, read_in, cuts, strict=True):
            reading = float(tick.p_max.max())
            if state in CARRIED:
                trial[f"carried: {state}"].append(reading)
            elif state == "feel":
                trial["feel: shutting the pair"].append(reading)
            elif state == "cut_paper":
                key = "paper: closed, pressing" if through else "paper: cutting"
                trial[key if engaged else "paper: before the sheet"].append(reading)
            elif state == "cut_acrylic":
                trial["acrylic: pressing" if met else "acrylic: closing on it"].append(reading)
        for name, values in trial.items():
            phases[name] += values
            peaks[name].append(max(values))
        print(f"seed {seed}: {result.verdict.why}")
    print(f"\nthe thumb's p_max (raw units above the baseline), {trials} trials")
    print(f"{'phase':<28} {'frames':>6} {'median':>7} {'95 %':>7} {'max':>7} "
          f"{'lowest trial max':>17}")  # fmt: skip
    for name, values in phases.items():
        v = np.array(values)
        print(f"{name:<28} {len(v):>6} {np.median(v):>7.0f} {np.percentile(v, 95):>7.0f} "
              f"{v.max():>7.0f} {min(peaks[name]):>17.0f}")  # fmt: skip


if __name__ == "__main__":
    main()
