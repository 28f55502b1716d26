"""The simulations the Simulate mode runs in the background, each filling a
:class:`~handloom.studio.sim_recording.Recording` as it goes: a task's trial (the task stage's
own trial runner, followed frame by frame), and free play (the motors' goals set by sliders, a
ball placed by hand)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.hand import SimHand
from handloom.sim.readout import LOGGED_FRAME_RATE_HZ, NoiseModel
from handloom.studio.sim_recording import Recording, mocap_rows, rezeroing
from handloom.tasks.controller import Tick
from handloom.tasks.hand_model import HandFiles
from handloom.tasks.registry import Task
from handloom.tasks.tactile import TactileProcessor, patches
from handloom.tasks.trial import TrialResult, run_trial, trial_setup

BALL_RADIUS = 0.02  # m: a tennis-ball-sized thing to press the fingers on
FRAME_S = 1 / LOGGED_FRAME_RATE_HZ  # s: free play ticks at the read-out's rate, as a trial does
LONGEST_PLAY = round(LOGGED_FRAME_RATE_HZ * 600)  # frames kept of free play: its last ten minutes


class Stopped(Exception):
    """Raised in a trial's follower to end the trial early (Stop was pressed)."""


@dataclass
class TrialRun:
    """A task's trial on a thread: :attr:`recording` fills as it runs; :attr:`result` at its
    end (or :attr:`error`)."""

    recording: Recording
    thread: threading.Thread
    stop: threading.Event
    result: TrialResult | None = None
    error: str | None = None


def start_trial(task: Task, hand: HandFiles, seed: int, progress: Callable[[float], None],
                done: Callable[[Recording], None]) -> TrialRun:  # fmt: skip
    """Start a trial of ``task`` on ``hand``; ``progress`` is told the simulated seconds as a
    fraction of the machine's time limit, and ``done`` the recording once it has its verdict."""
    machine = task.machine()
    # the same compiled model the trial will step (built from the same seed), for drawing
    model = trial_setup(task, hand, seed, machine).model
    recording = Recording(
        f"{task.name} seed {seed}",
        model,
        [],
        dict(machine.thresholds),
        TactileProcessor(patches(hand.sensor_map), machine.baseline_frames),
    )
    recording.fingers = recording.tactile.fingers
    recording.state_names = list(machine.states)
    recording.rezero_states = rezeroing(machine)
    stop = threading.Event()

    def follow(tick: Tick, data: mujoco.MjData) -> None:
        if stop.is_set():
            raise Stopped
        recording.add(tick.time, data.qpos, mocap_rows(model, data), tick.frame, tick.state,
                      tick.p_max)  # fmt: skip
        progress(min(1.0, tick.time / machine.time_limit_s))

    def work() -> None:
        try:
            run.result = run_trial(task, hand, seed, machine, follow=follow)
            verdict = run.result.verdict
            recording.verdict = (
                f"{'success' if verdict.success else 'FAIL'} seed {seed}: {verdict.why}"
            )
        except Stopped:
            recording.verdict = (
                f"stopped at {recording.frames[-1].time if recording.frames else 0:.1f} s"
            )
        except Exception as error:  # shown in the panel, not lost on a thread
            run.error = f"{type(error).__name__}: {error}"
            recording.verdict = f"failed: {run.error}"
        finally:
            recording.done = True
            done(recording)

    run = TrialRun(recording, threading.Thread(target=work, daemon=True), stop)
    run.thread.start()
    return run


class FreePlay:
    """The hand held still, palm up, its motors' goals from :attr:`goals`, a ball (a mocap
    body: it stays where it is put) at :attr:`ball`; steps in real time on a thread."""

    def __init__(self, hand: HandFiles, ball: NDArray[np.float64]) -> None:
        spec = mujoco.MjSpec.from_file(str(hand.xml))
        body = spec.worldbody.add_body(name="ball", mocap=True, pos=list(map(float, ball)))
        body.add_geom(name="ball", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                      size=[BALL_RADIUS, 0, 0], rgba=[0.85, 0.85, 0.8, 1.0])  # fmt: skip
        spec.option.gravity = [0.0, 0.0, 0.0]  # the hand hangs from nothing: it is held
        self.model = spec.compile()
        self.sim = SimHand(self.model, NoiseModel(seed=0))
        self.ball_id = int(self.model.body("ball").mocapid[0])
        self.ranges: dict[str, tuple[float, float]] = {}
        for m in self.sim.motors:
            low, high = (float(v) for v in self.model.joint(m).range)
            self.ranges[m] = (low, high)
        self.goals = {m: min(max(0.0, low), high) for m, (low, high) in self.ranges.items()}
        self.ball = np.asarray(ball, dtype=np.float64)
        tactile = TactileProcessor(patches(hand.sensor_map))
        self.recording = Recording("free play", self.model, tactile.fingers, {"grasp": 25.0},
                                   tactile, ["free play"])  # fmt: skip
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def start(self) -> None:
        self.thread.start()

    def _run(self) -> None:
        sim, data = self.sim, self.sim.data
        started = time.perf_counter()
        try:
            while not self.stop.is_set():
                sim.set_motor_goals(dict(self.goals))
                data.mocap_pos[self.ball_id] = self.ball
                sim.step(FRAME_S)
                self.recording.add(sim.time, data.qpos, mocap_rows(self.model, data),
                                   sim.tactile_frame(), "free play")  # fmt: skip
                with self.recording.lock:
                    if len(self.recording.frames) > LONGEST_PLAY:
                        del self.recording.frames[: len(self.recording.frames) - LONGEST_PLAY]
                ahead = sim.time - (time.perf_counter() - started)
                if ahead > 0:  # no faster than real time: the sliders are felt as they move
                    self.stop.wait(ahead)
        finally:
            self.recording.done = True
            self.recording.verdict = f"free play stopped at {sim.time:.1f} s"
