"""Benchmark the task stage, and make docs/tasks.md's table; prints JSON.

For each registered task: its success rate over 20 seeded trials on its own paper hand and on
the wrong hands (the wing-screw finger on the egg task, …), the time per trial and its
real-time factor; and, side by side on the same trial, the simulation alone (the recorded motor
goals and wrist poses replayed into the same scene through the same arm's path, the scene's
watch still on, the simulated board making its frames) against the full trial (frames
processed, the machine run, the trial recorded): the controller's share of the time, and that
share with the board's frames counted on the controller's side too.

    .venv/bin/python benchmarks/bench_tasks.py            # 20 trials a pair
    .venv/bin/python benchmarks/bench_tasks.py 5          # fewer
    .venv/bin/python benchmarks/bench_tasks.py 3 --against OTHER/src

``--against SRC`` compares two versions of the code side by side in one run instead: each
paper hand's own task, the same seeds, run in turn by this checkout's ``src`` and by ``SRC``
(each trial a fresh process, the two versions interleaved so that neither always runs on a
busier machine): seconds per trial (wall, setup included) and real-time factor of each, and
their ratio.
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from handloom.sim.hand import SimHand
from handloom.sim.readout import NoiseModel
from handloom.tasks.board_hand import BoardHand
from handloom.tasks.hand_model import HandFiles, hand_files
from handloom.tasks.registry import Task, tasks
from handloom.tasks.sim_hand import TaskSimHand
from handloom.tasks.trial import TrialResult, run_trial, trial_setup

REPEATS = 7
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
# The wrong hands each task is tried on (the issue's: the wing-screw finger on the egg, …).
WRONG = {"egg": ("wing_screw", "water_bottle"), "wing_screw": ("egg",),
         "water_bottle": ("wing_screw",), "scissors": ("egg",)}  # fmt: skip


def _replay(task: Task, hand: HandFiles, result: TrialResult, frames: bool = True) -> float:
    """Processor seconds to step the trial's scene with the recorded goals and wrist poses only:
    the same physics, the arm moving the mount through each frame as in the trial
    (``TaskSimHand.advance``), the scene's watch on, and (with ``frames``) the simulated board
    making its frame each tick, as it does whether anything reads it; no processing, no
    machine, no record."""
    machine = task.machine()
    setup = trial_setup(task, hand, result.seed, machine)  # the trial's scene, mount and cables
    scene = setup.scene
    sim = SimHand(setup.model, NoiseModel(seed=result.seed))
    # With frames, the board's clock as in the trial (scanned while stepping, read on arrival).
    driven = (BoardHand(sim, machine.frame_rate_hz, scene.monitor) if frames
              else TaskSimHand(sim, scene.monitor))  # fmt: skip
    times = [tick.time for tick in result.ticks]
    start = time.process_time()
    driven.advance(times[0])  # the first frame's arrival
    for tick, then in zip(result.ticks[:-1], times[1:], strict=True):
        if frames:
            driven.tactile_frame()
        driven.set_motor_goals(tick.goals)
        driven.move_wrist(tick.flange[:3], tick.flange[3:])
        driven.advance(then - driven.time)
    if frames:
        driven.tactile_frame()  # the trial reads one more, at its end state
    return time.process_time() - start


def _pair(task: Task, hand_name: str, trials: int, folder: Path) -> dict[str, object]:
    hand = hand_files(EXAMPLES / f"{hand_name}.json", folder / hand_name)
    results = [run_trial(task, hand, seed) for seed in range(trials)]
    ran = [r for r in results if r.ticks]
    row: dict[str, object] = {
        "task": task.name,
        "hand": hand_name,
        "trials": trials,
        "successes": sum(r.verdict.success for r in results),
        "failures": sorted({r.verdict.why.split(";")[0] for r in results if not r.verdict.success}),
    }
    if ran:
        simulated = sum(r.simulated_s for r in ran)
        wall = sum(r.wall_s + r.setup_s for r in ran)
        full = ran[0]
        # Side by side, interleaved (the machine is shared): medians of REPEATS each. The
        # simulation's side makes the board's frames (sim/readout.py) as a real board would;
        # "controller_share_frames_included" counts making them on the controller's side too.
        runs: dict[str, list[float]] = {"loop": [], "replay": [], "bare": []}
        measure = {
            "loop": lambda: run_trial(task, hand, full.seed).cpu_s,
            "replay": lambda: _replay(task, hand, full),
            "bare": lambda: _replay(task, hand, full, frames=False),
        }
        for k in range(REPEATS):  # the order turns each round: none always runs after another
            for name in [*measure][k % 3 :] + [*measure][: k % 3]:
                runs[name].append(measure[name]())
        loop, replay = statistics.median(runs["loop"]), statistics.median(runs["replay"])
        physics = statistics.median(runs["bare"])
        row |= {
            "seconds_per_trial": round(wall / len(ran), 2),
            "simulated_s_per_trial": round(simulated / len(ran), 2),
            "real_time_factor": round(simulated / wall, 2),
            "setup_s_per_trial": round(sum(r.setup_s for r in ran) / len(ran), 2),
            "loop_cpu_s_full": round(loop, 3),
            "loop_cpu_s_simulation_only": round(replay, 3),
            "loop_cpu_s_physics_only": round(physics, 3),
            "controller_share": round((loop - replay) / replay, 3),
            "controller_share_frames_included": round((loop - physics) / physics, 3),
        }
    return row


def _one_trial(task_name: str, seed: int, folder: Path) -> dict[str, float]:
    """One trial of a paper hand's own task, timed (the ``--trial`` worker's answer)."""
    task = tasks()[task_name]
    hand = hand_files(EXAMPLES / f"{task_name}.json", folder / task_name)
    result = run_trial(task, hand, seed)
    return {"wall_s": result.wall_s + result.setup_s, "simulated_s": result.simulated_s,
            "success": float(result.verdict.success)}  # fmt: skip


def _against(other_src: Path, count: int) -> list[dict[str, object]]:
    """Each paper hand's own task, ``count`` seeds, run by this checkout and by ``other_src``."""
    import os
    import subprocess

    ours = Path(__file__).resolve().parent.parent / "src"
    # each version builds its hands once (their MJCF differ), then reuses them
    folders = {
        label: Path(tempfile.mkdtemp(prefix=f"bench-{label}-")) for label in ("this", "other")
    }
    rows = []
    for name in tasks():
        times: dict[str, list[dict[str, float]]] = {"this": [], "other": []}
        for seed in range(count):
            order = [("this", ours), ("other", other_src)]
            for label, src in order if seed % 2 == 0 else order[::-1]:
                env = dict(os.environ, PYTHONPATH=str(src))
                out = subprocess.run(
                    [sys.executable, __file__, "--trial", name, str(seed), str(folders[label])],
                    env=env, capture_output=True, text=True, check=True,
                )  # fmt: skip
                times[label].append(json.loads(out.stdout.strip().splitlines()[-1]))
        row: dict[str, object] = {"task": name, "trials": count}
        for label, runs in times.items():
            wall = sum(r["wall_s"] for r in runs)
            row[label] = {
                "seconds_per_trial": round(wall / len(runs), 2),
                "real_time_factor": round(sum(r["simulated_s"] for r in runs) / wall, 2),
                "successes": int(sum(r["success"] for r in runs)),
            }
        this, other = row["this"], row["other"]
        assert isinstance(this, dict) and isinstance(other, dict)
        row["time_ratio_this_over_other"] = round(
            this["seconds_per_trial"] / other["seconds_per_trial"], 3
        )
        rows.append(row)
    return rows


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--trial":  # a worker: one timed trial, as JSON
        print(json.dumps(_one_trial(sys.argv[2], int(sys.argv[3]), Path(sys.argv[4]))))
        sys.exit(0)
    if "--against" in sys.argv:
        at = sys.argv.index("--against")
        count = int(sys.argv[1]) if at > 1 else 3
        started = time.perf_counter()
        compared = _against(Path(sys.argv[at + 1]).resolve(), count)
        print(json.dumps({"rows": compared, "other_src": sys.argv[at + 1],
                          "run_s": round(time.perf_counter() - started, 1)}, indent=2))  # fmt: skip
        sys.exit(0)
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    folder = Path(tempfile.mkdtemp(prefix="bench-tasks-"))
    started = time.perf_counter()
    rows = []
    for name, task in tasks().items():
        for hand_name in (name, *WRONG.get(name, ())):
            rows.append(_pair(task, hand_name, count, folder))
    print(json.dumps({"rows": rows, "run_s": round(time.perf_counter() - started, 1)}, indent=2))
