"""One seeded trial of a task on a hand, and a run of trials.

A trial: the task's scene is added to the hand's MJCF, the mount is put where the machine's
start state says, the read-out's noise (offsets, drift, the layers' shift) is drawn from the
seed, and the controller ticks once a frame until it reaches an end state or the machine's time
runs out. The board scans a frame at the machine's frame rate and each arrives one transfer time
later (``tasks/board_hand.py``); a tick reads the newest frame that has arrived. The scene's
judge then says whether the task was done, and why not.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.sim.hand import SimHand
from handloom.sim.readout import NoiseModel, ResponseModel
from handloom.tasks.baselines import baseline_hand
from handloom.tasks.board_hand import BoardHand
from handloom.tasks.controller import Controller, Pose, Tick, motors_of
from handloom.tasks.hand_model import HandFiles
from handloom.tasks.interface import Hand
from handloom.tasks.machine import GROUPS, Machine, Waypoint, hand_turn
from handloom.tasks.pretension import PRETENSION, draw_pretension, set_pretension
from handloom.tasks.registry import Task
from handloom.tasks.scene import Scene, TrialRecord, Verdict, scene_ranges
from handloom.tasks.tactile import TactileProcessor, patches

# Called once a frame with the trial's MuJoCo model and data (e.g. to draw a video frame).
Watcher = Callable[[mujoco.MjModel, mujoco.MjData], None]
# Called once a frame with what the controller saw and did, and the physics' state then (the
# Studio follows a trial with it); an exception raised in it stops the trial.
Follower = Callable[[Tick, mujoco.MjData], None]


@dataclass
class TrialResult:
    task: str
    hand: str
    seed: int
    verdict: Verdict
    failed_state: str | None  # the state the machine failed in, if it did (None if refused)
    fingers: list[str]
    motors: list[str]
    thresholds: dict[str, float]
    ticks: list[Tick]
    object_pose: NDArray[np.float64]
    transitions: list[tuple[float, str]]
    values: dict[str, float]
    simulated_s: float
    wall_s: float  # the trial's loop: stepping, frames, the controller
    setup_s: float = 0.0  # the scene added and the model compiled
    cpu_s: float = 0.0  # the loop's processor time (steadier than wall time on a busy machine)
    # per frame: MuJoCo's joint positions (hand and scene), and where the mount really was
    qpos: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 0)))
    mount_pose: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 7)))
    # per frame: where the hand's root really was, read with the object's pose (the judges' frame)
    hand_pose: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 7)))
    # why the hand was turned away before any state ran (no physics), if it was
    refused: str | None = None
    controller: str = "machine"  # or a baseline: "blind", "frozen" (tasks/baselines.py)

    def summary(self) -> dict[str, object]:
        return {
            "seed": self.seed,
            "controller": self.controller,
            "success": self.verdict.success,
            "why": self.verdict.why,
            **({"parts": dict(self.verdict.parts)} if self.verdict.parts else {}),
            "failed_state": self.failed_state,
            "refused": self.refused,
            "states": [s for _, s in self.transitions],
            "simulated_s": round(self.simulated_s, 2),
            "values": {k: round(v, 4) for k, v in self.values.items()},
        }


def _noise(seed: int, scale: float) -> NoiseModel:
    """The read-out's noise model for ``seed``, its read noise and drift ``scale`` times the
    board model's (the scene draws the scale from its ``noise_scale`` range)."""
    base = NoiseModel(seed=seed)
    if scale == 1.0:
        return base
    return dataclasses.replace(base, noise=base.noise * scale, drift=base.drift * scale)


def flange_for(scene: Scene, grasp_point: NDArray[np.float64]) -> Callable[[Waypoint], Pose]:
    """A waypoint (the grasp point in the scene's frame, the hand's turn and the wrist's) → the
    flange's pose."""

    def to_flange(waypoint: Waypoint) -> Pose:
        turn = scene.turn * hand_turn(waypoint.turn_deg, waypoint.wrist_deg)
        target = scene.origin + scene.turn.apply(np.asarray(waypoint.position, dtype=np.float64))
        return target - turn.apply(grasp_point), turn

    return to_flange


def unfit(
    machine: Machine, fingers: list[str], hand: Hand, plain: Sequence[str] = ()
) -> str | None:
    """Why a hand with these sensorised fingers (and ``hand``'s motors) cannot run ``machine``
    at all, or None; ``plain`` are its covers with no sensing stitches, named as such."""
    for name, state in machine.states.items():
        for t in state.next:
            if t.when.startswith("fingers_") and (t.count or 1) > len(fingers):
                return (
                    f"state {name} needs {t.count} sensorised fingers; the hand has "
                    f"{len(fingers)} ({', '.join(fingers)})"
                )
            missing = [f for f in t.fingers or () if f not in fingers]
            if missing:
                unsensed = [f for f in missing if f in plain]
                why = (
                    f" ({', '.join(unsensed)}: a cover with no sensing stitches)"
                    if unsensed
                    else ""
                )
                return (
                    f"state {name} reads the fingers {', '.join(missing)}{why}; the hand's "
                    f"sensorised fingers are {', '.join(fingers) or 'none'}"
                )
        for group in (*state.ramp, *state.motors):
            if group in GROUPS and group != "all" and not motors_of(hand, group):
                return f"state {name} moves the {group} motors; the hand has none"
            if group not in (*GROUPS, *hand.motors):
                has = f"the hand's are {', '.join(hand.motors)}" if hand.motors else "it has none"
                return f"state {name} moves the motor {group}; {has}"
    return None


@dataclass
class TrialSetup:
    """A trial's compiled model (the hand in the task's scene for one seed), before it runs."""

    model: mujoco.MjModel
    scene: Scene
    to_flange: Callable[[Waypoint], Pose]


def trial_setup(task: Task, hand: HandFiles, seed: int, machine: Machine) -> TrialSetup:
    """The task's scene for ``seed`` added to the hand's MJCF, the mount where the machine's
    start state puts it, compiled: the same for a run and for a replay of its log."""
    rng = np.random.default_rng(seed)
    spec = mujoco.MjSpec.from_file(str(hand.xml))
    cables = [tendon.name for tendon in spec.tendons]  # the hand's own, before the scene's
    ranges = scene_ranges(task.name, machine.scene)
    scene = task.build(spec, hand.info, rng, ranges)
    tension = draw_pretension(rng, ranges)  # drawn after the scene's: its draws stay as they were
    if tension is not None:
        set_pretension(spec, cables, tension)
        scene.values[PRETENSION] = tension
    anchor = hand.info.grasp_point if scene.anchor is None else scene.anchor
    to_flange = flange_for(scene, anchor)
    position, turn = to_flange(machine.waypoints[machine.states[machine.start].wrist[0]])
    x, y, z, w = turn.as_quat()
    mount = spec.body("mount")
    mount.pos, mount.quat = position.tolist(), [w, x, y, z]
    flange = spec.body("flange")  # a hand hung from the arm on a weld (tasks/arm_weld.py)
    if flange is not None:  # starts there too, not where the design put it for one step
        flange.pos, flange.quat = position.tolist(), [w, x, y, z]
    return TrialSetup(spec.compile(), scene, to_flange)


def _has_body(model: mujoco.MjModel, name: str) -> bool:
    return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)) >= 0


def failed_state(machine: Machine, entered: list[str], outcome: str | None) -> str:
    """The state a trial that did not succeed stopped in: the one that led into the failing
    end state, or the one that failed where it stands (a ``continue`` with nothing left to go
    on with), or the one the time ran out in."""
    ended = machine.states[entered[-1]].end is not None
    if outcome == "failure" and ended and len(entered) > 1:
        return entered[-2]
    return entered[-1]


def run_trial(task: Task, hand: HandFiles, seed: int, machine: Machine | None = None,
              watch: Watcher | None = None, follow: Follower | None = None,
              response: ResponseModel | None = None, controller: str = "machine"
              ) -> TrialResult:  # fmt: skip
    """One trial; ``response``: the knit's response model, if not the default
    (``docs/simulation.md``); ``controller`` runs a baseline instead of the hand as it is
    (``blind``: it feels nothing; ``frozen``: its motors never move and its wrist never turns;
    tasks/baselines.py)."""
    import time

    started = time.perf_counter()
    machine = machine or task.machine()
    setup = trial_setup(task, hand, seed, machine)
    model, scene, to_flange = setup.model, setup.scene, setup.to_flange
    sim = SimHand(model, _noise(seed, scene.values.get("noise_scale", 1.0)))
    if response is not None:
        sim.readout.response = response
    driven = BoardHand(sim, machine.frame_rate_hz, scene.monitor)
    seen = baseline_hand(driven, controller)
    tactile = TactileProcessor(patches(hand.sensor_map), machine.baseline_frames)
    plain = [str(c["name"]) for c in hand.sensor_map["covers"]
             if str(c["name"]) not in tactile.fingers]  # fmt: skip
    cannot = unfit(machine, tactile.fingers, driven, plain)
    if cannot is not None:  # refused before any state ran: no state failed
        return TrialResult(task.name, hand.name, seed, Verdict(False, f"unfit hand: {cannot}"),
                           None, tactile.fingers, driven.motors,
                           dict(machine.thresholds), [], np.zeros((0, 7)), [], scene.values,
                           0.0, time.perf_counter() - started, refused=cannot,
                           controller=controller)  # fmt: skip
    runner = Controller(machine, seen, tactile, to_flange)
    dt = 1.0 / machine.frame_rate_hz
    ticks, poses, qpos, mounts = [], [], [], []
    others = {name: model.body(name).id for name in scene.also_logged}
    other_poses: dict[str, list[NDArray[np.float64]]] = {name: [] for name in others}
    setup_s = time.perf_counter() - started
    started, cpu = time.perf_counter(), time.process_time()
    logged = model.body(scene.object_body).id  # looked up once: the loop runs once a frame
    arm = int(model.body("mount").mocapid[0])
    # The hand's root as it really is (welded scenes hang it on a free "flange"), read at the
    # same instant as the object: the pose sent leads it by up to a frame (12 mm in a shake).
    root = model.body("flange" if _has_body(model, "flange") else "mount").id
    held_by = []
    frame = 0
    driven.advance_to_tick(frame)  # the first frame arrives one transfer after it was scanned
    while True:
        ticks.append(runner.tick(dt))
        poses.append(np.concatenate([sim.data.xpos[logged], sim.data.xquat[logged]]))
        for name, body in others.items():
            other_poses[name].append(np.concatenate([sim.data.xpos[body], sim.data.xquat[body]]))
        qpos.append(sim.data.qpos.copy())
        mounts.append(np.concatenate([sim.data.mocap_pos[arm], sim.data.mocap_quat[arm]]))
        held_by.append(np.concatenate([sim.data.xpos[root], sim.data.xquat[root]]))
        if watch is not None:
            watch(model, sim.data)
        if follow is not None:
            follow(ticks[-1], sim.data)
        if runner.outcome is not None or sim.time >= machine.time_limit_s:
            break
        frame += 1
        driven.advance_to_tick(frame)
    record = TrialRecord(
        times=np.array([t.time for t in ticks]),
        states=[t.state for t in ticks],
        object_pose=np.array(poses),
        others={name: np.array(p) for name, p in other_poses.items()},
        flange=np.array(held_by),
        p_max=np.array([t.p_max for t in ticks]),
        outcome=runner.outcome,
        why=runner.why,
    )
    failed = None
    if runner.outcome == "success":
        verdict = scene.judge(record)
    else:
        failed = failed_state(machine, [s for _, s in runner.transitions], runner.outcome)
        why = runner.why if runner.outcome else f"out of time ({machine.time_limit_s} s)"
        judged = scene.judge(record)  # what else went wrong (the egg broke, say), if anything
        also = "" if judged.success else f"; {judged.why}"
        verdict = Verdict(False, f"failed in state {failed}: {why}{also}", judged.parts)
    return TrialResult(
        task=task.name,
        hand=hand.name,
        seed=seed,
        verdict=verdict,
        failed_state=failed,
        fingers=tactile.fingers,
        motors=driven.motors,
        thresholds=dict(machine.thresholds),
        ticks=ticks,
        object_pose=record.object_pose,
        transitions=runner.transitions,
        values=scene.values,
        simulated_s=sim.time,
        wall_s=time.perf_counter() - started,
        setup_s=setup_s,
        cpu_s=time.process_time() - cpu,
        qpos=np.array(qpos),
        mount_pose=np.array(mounts),
        hand_pose=record.flange,
        controller=controller,
    )
