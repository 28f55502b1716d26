"""Benchmark the read-out's models: what the knit's response (saturation, hysteresis, creep, the
matrix's ghosts) and the board's clock (a frame scanned while the physics steps, read when it
has arrived) add to a trial. Prints JSON.

Side by side in one run, interleaved, on each paper hand's own task (seed 0): the trial with the
knit's response against the same trial read by the ideal sensor (``ResponseModel(enabled=False)``:
linear, instant, no ghosts), processor seconds per simulated second; and one frame's cost with
each, on the egg hand's 24 sensing points, a few pressed as in a grasp.

    .venv/bin/python benchmarks/bench_readout.py        # 3 rounds
    .venv/bin/python benchmarks/bench_readout.py 1      # fewer
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from handloom.sim.hand import SimHand
from handloom.sim.readout import LOGGED_FRAME_RATE_HZ, NoiseModel, Readout, ResponseModel
from handloom.tasks.board_hand import BoardHand
from handloom.tasks.hand_model import hand_files
from handloom.tasks.registry import tasks
from handloom.tasks.sim_hand import TaskSimHand
from handloom.tasks.trial import run_trial

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
IDEAL = ResponseModel(enabled=False)


def _frame_us(response: ResponseModel, frames: int = 2000) -> float:
    """Microseconds a frame on a 32 × 32 board with 24 points, 6 of them pressed."""
    channels = tuple((r, c) for r in range(4) for c in range(6))
    readout = Readout(channels, 32, 32, NoiseModel(seed=1), response)
    forces = np.zeros(len(channels))
    forces[[0, 1, 6, 7, 12, 13]] = [3.0, 5.0, 2.0, 4.0, 1.0, 6.0]
    start = time.process_time()
    for k in range(frames):
        readout.frame(forces * (1 + 0.1 * np.sin(k)), k / 6.9)
    return 1e6 * (time.process_time() - start) / frames


def _clock_cost(xml: Path, rounds: int) -> dict[str, float]:
    """Processor seconds to step 2 simulated seconds of the egg hand at rest, frames read once a
    frame period: by the board's clock (scanned while stepping, read on arrival) and read at
    once (the loop before the clock), interleaved, medians."""
    runs: dict[str, list[float]] = {"clocked": [], "instant": []}
    period = 1 / LOGGED_FRAME_RATE_HZ
    for _ in range(rounds):
        sim = SimHand.load(xml, NoiseModel(seed=0))
        clocked = BoardHand(sim, LOGGED_FRAME_RATE_HZ)
        start = time.process_time()
        for k in range(round(2 / period)):
            clocked.advance_to_tick(k)
            clocked.tactile_frame()
        runs["clocked"].append(time.process_time() - start)
        instant = TaskSimHand(SimHand.load(xml, NoiseModel(seed=0)))
        start = time.process_time()
        for _ in range(round(2 / period)):
            instant.advance(period)
            instant.tactile_frame()
        runs["instant"].append(time.process_time() - start)
    return {k: round(statistics.median(v), 3) for k, v in runs.items()}


def main(rounds: int) -> dict[str, object]:
    folder = Path(tempfile.mkdtemp(prefix="bench-readout-"))
    rows = []
    xmls: dict[str, Path] = {}
    for name, task in tasks().items():
        hand = hand_files(EXAMPLES / f"{name}.json", folder / name)
        xmls[name] = hand.xml
        per: dict[str, list[float]] = {"knit": [], "ideal": []}
        outcome: dict[str, str] = {}
        for k in range(rounds):  # the order turns each round: neither always runs second
            for label in ("knit", "ideal")[k % 2 :] + ("knit", "ideal")[: k % 2]:
                result = run_trial(task, hand, 0, response=None if label == "knit" else IDEAL)
                per[label].append(result.cpu_s / max(result.simulated_s, 1e-9))
                outcome[label] = result.verdict.why[:80]
        knit, ideal = statistics.median(per["knit"]), statistics.median(per["ideal"])
        rows.append({
            "task": name,
            "cpu_s_per_simulated_s_knit": round(knit, 3),
            "cpu_s_per_simulated_s_ideal": round(ideal, 3),
            "added": round(knit / ideal - 1, 3),
            "verdicts": outcome,
        })  # fmt: skip
    return {
        "rounds": rounds,
        "clock_cpu_s_for_2_simulated_s": _clock_cost(xmls["egg"], 5),
        "frame_us_knit": round(_frame_us(ResponseModel()), 1),
        "frame_us_ideal": round(_frame_us(IDEAL), 1),
        "rows": rows,
    }


if __name__ == "__main__":
    print(json.dumps(main(int(sys.argv[1]) if len(sys.argv) > 1 else 3), indent=2))
