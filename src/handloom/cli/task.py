"""The ``task`` commands: run one of the paper's tasks on a design in simulation, and list them."""

from __future__ import annotations

import json
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from handloom.cli.app import JsonOpt, consoles, fail
from handloom.cli.sim import default_cache
from handloom.errors import HandloomError

if TYPE_CHECKING:  # the task stage loads only when a task command runs
    from handloom.tasks.hand_model import HandFiles
    from handloom.tasks.machine import Machine
    from handloom.tasks.registry import Task
    from handloom.tasks.trial import TrialResult, Watcher

task_app = typer.Typer(
    help="Tasks: the paper's four tasks run on a design in simulation, under tactile "
    "finite-state controllers.",
    no_args_is_help=True,
)


@task_app.command("list")
def list_command(as_json: JsonOpt = False) -> None:
    """Name the tasks and what each needs of a hand."""
    from handloom.sim.readout import transfer_time
    from handloom.tasks.registry import tasks

    out, _ = consoles()
    known = tasks()
    if as_json:
        out.print(json.dumps([{"task": t.name, "does": t.summary, "needs": t.needs}
                              | t.readout()
                              | {"scene_ranges": {k: list(v) for k, v in t.machine().scene.items()}}
                              for t in known.values()], indent=2))  # fmt: skip
        return
    for t in known.values():
        drawn = ", ".join(f"{k} {lo:g}..{hi:g}" for k, (lo, hi) in t.machine().scene.items())
        out.print(f"{t.name}: {t.summary}\n  needs: {t.needs}\n  read-out: "
                  f"{t.machine().frame_rate_hz:g} frames a second, each "
                  f"{1000 * transfer_time():.1f} ms late (its transfer)\n"
                  f"  drawn per trial: {drawn}")  # fmt: skip


@task_app.command("run")
def run_command(
    name: Annotated[
        str,
        typer.Argument(
            metavar="TASK",
            help="egg, wing_screw, water_bottle or scissors (handloom task list)",
            show_default=False,
        ),
    ],
    design: Annotated[
        Path, typer.Argument(help="The design file (JSON), or a build folder.", show_default=False)
    ],
    trials: Annotated[int, typer.Option(min=1, help="How many trials, seeds S, S+1, ...")] = 1,
    seed: Annotated[int, typer.Option(help="The first trial's seed.")] = 0,
    video: Annotated[Path | None, typer.Option(help="Draw the first trial (.mp4 or .gif).")] = None,
    log: Annotated[Path | None, typer.Option(help="Write every trial's HDF5 log.")] = None,
    plot: Annotated[
        Path | None,
        typer.Option(help="Plot the first trial's p_max per finger (.png, .svg or .pdf)."),
    ] = None,
    machine: Annotated[
        Path | None, typer.Option(help="A machine file (TOML) instead of the task's own.")
    ] = None,
    controller: Annotated[
        str,
        typer.Option(
            help="machine: the task's machine on the hand as it is; blind: the same machine "
            "on a hand that feels nothing (every frame its baseline); frozen: its motors never "
            "move. A judge should fail both baselines."
        ),
    ] = "machine",
    as_json: JsonOpt = False,
) -> None:
    """Run TASK on DESIGN: print each trial's success and why (which state failed), and the
    success rate; optionally write the log, the plot and a video. Exit 0 even if trials fail."""
    from handloom.tasks.baselines import CONTROLLERS
    from handloom.tasks.hand_model import hand_files
    from handloom.tasks.machine import load_machine
    from handloom.tasks.registry import task

    out, err = consoles()
    if controller not in CONTROLLERS:
        fail(f"--controller {controller!r}: the controllers are {', '.join(CONTROLLERS)}")
    for target in (video, log, plot):
        if target is not None and not target.parent.is_dir():
            fail(f"{target}: its folder {target.parent} does not exist")
    try:
        chosen = task(name)
        rules = load_machine(machine) if machine else chosen.machine()
        with ExitStack() as stack:
            recorder = None
            if video is not None:  # refused here, before any work, if it cannot be written
                from handloom.tasks.video import VideoRecorder

                recorder = stack.enter_context(VideoRecorder(video))
            if not as_json:
                err.print(f"building the simulation of {design} ...")
            hand = hand_files(design, cache=default_cache())
            results = _run(chosen, hand, rules, seed, trials, recorder, as_json, controller)
            if log is not None:
                from handloom.tasks.log import write_log

                write_log(log, results)
            if plot is not None:
                from handloom.tasks.plot import plot_trial

                plot_trial(results[0], plot)
        if recorder is not None and not recorder.frames:
            err.print(f"no video written to {video}: the first trial did not run")
    except HandloomError as error:
        fail(str(error))
    except OSError as error:
        fail(f"{error.filename}: {error.strerror}")
    successes = sum(r.verdict.success for r in results)
    kinds = _by_kind(results)
    if as_json:
        out.print(json.dumps({
            "task": chosen.name, "design": str(design), "controller": controller,
            "trials": len(results), "successes": successes, "rate": successes / len(results),
            **kinds, "verdicts": [r.summary() for r in results],
        }, indent=2))  # fmt: skip
        return
    apart = "".join(f"; {k.removesuffix('_bottles')}: {v['successes']}/{v['trials']}"
                    for k, v in kinds.items())  # fmt: skip
    baseline = "" if controller == "machine" else f" (the {controller} baseline)"
    out.print(f"{chosen.name} on {hand.name}{baseline}: {successes}/{len(results)} trials "
              f"succeeded ({100 * successes / len(results):.0f}%{apart})")  # fmt: skip


def _by_kind(results: list[TrialResult]) -> dict[str, dict[str, float]]:
    """The parts of the job judged apart, over the trials (the water bottle's full and empty
    bottles: a hand that bins every bottle unfelt sorts every empty one): ``full_bottles`` and
    ``empty_bottles``, each with its trials, successes and rate; nothing for the other tasks."""
    out: dict[str, dict[str, float]] = {}
    for r in results:
        for part, ok in r.verdict.parts.items():
            tally = out.setdefault(f"{part}s", {"trials": 0, "successes": 0, "rate": 0.0})
            tally["trials"] += 1
            tally["successes"] += int(ok)
    for tally in out.values():
        tally["rate"] = tally["successes"] / tally["trials"]
    return out


def _run(chosen: Task, hand: HandFiles, rules: Machine, seed: int, trials: int,
         recorder: Watcher | None, quiet: bool, controller: str) -> list[TrialResult]:  # fmt: skip
    from handloom.tasks.trial import run_trial

    out, _ = consoles()
    results = []
    for k in range(trials):
        result = run_trial(
            chosen, hand, seed + k, rules, recorder if k == 0 else None, controller=controller
        )
        results.append(result)
        if not quiet:
            mark = "ok  " if result.verdict.success else "FAIL"
            out.print(f"{mark} seed {result.seed}: {result.verdict.why} "
                      f"({result.simulated_s:.1f} s simulated, {result.wall_s:.1f} s)")  # fmt: skip
    return results


def register(app: typer.Typer) -> None:
    app.add_typer(task_app, name="task")
