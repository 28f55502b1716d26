"""A controller as data: the states, transitions, thresholds and wrist waypoints of one task,
read from a TOML file and checked before anything runs.

Each state may move the wrist along waypoints (or go on along the path an earlier state left
unfinished: ``wrist = "continue"``), set motor goals, and ramp motors at a speed; it leaves by
the first of its transitions whose condition holds, or it is an end state (``end = "success"``
or ``"failure"``). Motors are named by their joint, or by group: ``all``,
``flex`` (curl a finger toward its sensors), ``spread`` (turn it in the palm's plane; a
positive value turns every finger away from the palm's middle), and ``flex_distal`` /
``flex_proximal`` (the outermost flex motor of each finger / the flex motors before it), so one
file fits every hand that has what the task needs. ``docs/tasks.md`` lists the fields.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator
from scipy.spatial.transform import Rotation

from handloom.errors import HandloomError
from handloom.files import read_text

# A state's ``wrist = "continue"``: go on along the waypoints the last path left unreached.
CONTINUE = "continue"
# flex_distal: the outermost flex motor of each finger; flex_proximal: the flex motors before it
GROUPS = ("all", "flex", "spread", "flex_distal", "flex_proximal")
Condition = Literal[
    "baseline_done",  # the tactile baseline is taken (the first frames, before contact)
    "wrist_done",  # the wrist has reached the state's last waypoint
    "motors_done",  # every ramp of the state has reached its joint's end, and its motor is there
    "after",  # ``seconds`` in this state
    "fingers_over",  # at least ``count`` fingers (default all) at or over ``threshold``
    "fingers_under",  # at least ``count`` fingers (default all) under ``threshold``
]


class TaskFileError(HandloomError):
    """A task's machine file is malformed: the message names the file, the field and why."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Transition(_Strict):
    to: str
    when: Condition
    seconds: float | None = Field(default=None, gt=0)
    threshold: str | None = None
    count: int | None = Field(default=None, ge=1)
    fingers: tuple[str, ...] | None = None  # cover names of the sensor map; default all
    why: str = ""  # said when this transition ends the trial in failure


class Waypoint(_Strict):
    """Where the hand's grasp point goes, in the scene's frame (m), and the hand's turn (degrees
    about x, then y, then z, fixed axes); then the arm's last joint turns the hand by
    ``wrist_deg`` about its wrist axis (the hand's y, from the wrist to the fingertips; positive
    is clockwise looking along it)."""

    position: tuple[float, float, float]
    turn_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wrist_deg: float = 0.0


def hand_turn(turn_deg: tuple[float, float, float], wrist_deg: float) -> Rotation:
    """The hand's turn in the scene's frame for a waypoint's ``turn_deg`` and ``wrist_deg``."""
    return Rotation.from_euler("xyz", turn_deg, degrees=True) * Rotation.from_euler(
        "y", wrist_deg, degrees=True
    )


class Arc(_Strict):
    """Waypoints that turn the hand about one point: for each angle W of ``wrist_deg``, the
    waypoint ``NAME_W`` (``down_-40``, ``down_180``) turns the hand by ``turn_deg`` and then W
    about its wrist axis (as a waypoint does), placed so that the point ``pivot_m`` (m, in the
    hand's frame, from its grasp point: it turns with the hand) is at ``position``."""

    position: tuple[float, float, float]
    pivot_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turn_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wrist_deg: tuple[float, ...] = Field(min_length=1)

    def waypoints(self, name: str) -> dict[str, Waypoint]:
        out = {}
        for angle in self.wrist_deg:
            x, y, z = np.subtract(
                self.position, hand_turn(self.turn_deg, angle).apply(self.pivot_m)
            )
            at = (float(x), float(y), float(z))
            out[f"{name}_{angle:g}"] = Waypoint(
                position=at, turn_deg=self.turn_deg, wrist_deg=angle
            )
        return out


class State(_Strict):
    # Waypoints visited in turn, or (CONTINUE,): the ones the last state that moved the wrist
    # had not reached when it was left; none: the wrist holds where it is (and a path left
    # unfinished stays so, for a later state to continue).
    wrist: tuple[str, ...] = ()
    wrist_seconds: float = Field(default=1.0, gt=0)  # per leg
    motors: dict[str, float] = {}  # motor or group → its joint's goal (rad), clipped to its range
    ramp: dict[str, float] = {}  # motor or group → joint speed (rad/s; + flexes), to its end
    # Take the tactile baseline again on entering (as at the start): a second object is
    # weighed against a fresh zero, not one the read-out's drift has carried since the start.
    rezero: bool = False
    end: Literal["success", "failure"] | None = None
    why: str = ""  # an end state's reason
    next: tuple[Transition, ...] = ()

    @field_validator("wrist", mode="before")
    @classmethod
    def _one_waypoint(cls, value: object) -> object:
        return (value,) if isinstance(value, str) else value


class Machine(_Strict):
    task: str
    description: str
    start: str
    frame_rate_hz: float = Field(gt=0)
    baseline_frames: int = Field(default=15, ge=1)
    time_limit_s: float = Field(default=60.0, gt=0)  # a trial that runs longer fails
    thresholds: dict[str, float]
    waypoints: dict[str, Waypoint] = {}  # with those of the arcs, once parsed
    arcs: dict[str, Arc] = {}
    states: dict[str, State]
    # The scene's randomised ranges: name → [low, high], drawn uniformly each trial (the task's
    # scene module names what each is; a machine file without one uses the task's shipped one).
    scene: dict[str, tuple[float, float]] = {}


def _finished_on_entry(machine: Machine, reached: set[str]) -> dict[str, bool]:
    """Whether the wrist certainly has no unfinished path when each state is entered: every way
    in from a ``reached`` state leaves a path at its end (``wrist_done``) or comes from a state
    that holds the wrist and was itself entered so (the greatest such answer, so that a loop of
    holding states keeps it)."""
    finished = dict.fromkeys(machine.states, True)
    changed = True
    while changed:
        changed = False
        for name in reached:
            state = machine.states[name]
            for t in state.next:
                done = t.when == "wrist_done" if state.wrist else finished[name]
                if t.to in finished and finished[t.to] and not done:
                    finished[t.to], changed = False, True
    return finished


def _continue_problems(machine: Machine, reached: set[str]) -> list[str]:
    """Each way into a ``wrist = "continue"`` state that certainly has nothing to continue."""
    finished, out = _finished_on_entry(machine, reached), []
    for name in sorted(reached):
        state = machine.states[name]
        for k, t in enumerate(state.next):
            target = machine.states.get(t.to)
            if target is None or target.wrist != (CONTINUE,):
                continue
            if state.wrist and t.when == "wrist_done":
                why = "its path is at its end"
            elif not state.wrist and finished[name]:
                why = "it holds the wrist, and every path before it ran to its end"
            else:
                continue
            out.append(
                f"states.{t.to}.wrist: 'continue' has no unfinished path to go on with when "
                f"states.{name}.next[{k}] enters it ({why})"
            )
    return out


def _problems(machine: Machine) -> list[str]:
    out = []
    if CONTINUE in machine.waypoints:
        out.append(f"waypoints.{CONTINUE}: the name is taken (wrist = {CONTINUE!r}); rename it")
    for name, (low, high) in machine.scene.items():
        if not low <= high:
            out.append(f"scene.{name}: its low end {low:g} is above its high end {high:g}")
    if machine.start not in machine.states:
        out.append(f"start: {machine.start!r} is not a state")
    elif not machine.states[machine.start].wrist:
        out.append(f"states.{machine.start}: the start state names the wrist's first waypoint")
    elif CONTINUE in machine.states[machine.start].wrist:
        out.append(
            f"states.{machine.start}.wrist: the start state has no path to continue; it names "
            f"the wrist's first waypoint"
        )
    for name, state in machine.states.items():
        where = f"states.{name}"
        if CONTINUE in state.wrist and len(state.wrist) > 1:
            out.append(f"{where}.wrist: {CONTINUE!r} stands alone, not in a list of waypoints")
        for waypoint in state.wrist:
            if waypoint != CONTINUE and waypoint not in machine.waypoints:
                out.append(f"{where}.wrist: {waypoint!r} is not in [waypoints]")
        if state.end is not None and state.next:
            out.append(f"{where}: an end state has no transitions (next)")
        if state.end is None and not state.next:
            out.append(f"{where}: neither an end state nor any transition out")
        for k, t in enumerate(state.next):
            at = f"{where}.next[{k}]"
            if t.to not in machine.states:
                out.append(f"{at}.to: {t.to!r} is not a state")
            if t.when == "after" and t.seconds is None:
                out.append(f"{at}: 'after' needs seconds")
            if t.when.startswith("fingers_"):
                if t.threshold is None:
                    out.append(f"{at}: {t.when!r} needs a threshold")
                elif t.threshold not in machine.thresholds:
                    out.append(
                        f"{at}.threshold: {t.threshold!r} is not one of the thresholds "
                        f"{sorted(machine.thresholds)}"
                    )
    reached, todo = set(), [machine.start]
    while todo:
        name = todo.pop()
        if name in reached or name not in machine.states:
            continue
        reached.add(name)
        todo.extend(t.to for t in machine.states[name].next)
    if machine.start in machine.states:
        for name in machine.states:
            if name not in reached:
                out.append(f"states.{name}: cannot be reached from {machine.start!r}")
        if not any(machine.states[n].end == "success" for n in reached):
            out.append("states: no success end state can be reached")
        out.extend(_continue_problems(machine, reached))
    return out


def _with_arcs(machine: Machine) -> tuple[Machine, list[str]]:
    """``machine`` with its arcs' waypoints among its waypoints, and any name given twice."""
    waypoints, out = dict(machine.waypoints), []
    for arc_name, arc in machine.arcs.items():
        for name, waypoint in arc.waypoints(arc_name).items():
            if name in waypoints:
                out.append(f"arcs.{arc_name}: its waypoint {name!r} is already a waypoint")
            waypoints[name] = waypoint
    return machine.model_copy(update={"waypoints": waypoints}), out


def parse_machine(text: str, source: str) -> Machine:
    """The machine in TOML ``text``; ``source`` names it in errors."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as problem:
        raise TaskFileError(f"{source}: not valid TOML: {problem}") from None
    try:
        machine = Machine.model_validate(data)
    except ValidationError as problem:
        lines = []
        for e in problem.errors():
            where = ".".join(str(p) for p in e["loc"]) or "(top)"
            lines.append(f"{source}: {where}: {e['msg']}")
        raise TaskFileError("\n".join(lines)) from None
    machine, problems = _with_arcs(machine)
    problems += _problems(machine)
    if problems:
        raise TaskFileError("\n".join(f"{source}: {p}" for p in problems))
    return machine


def load_machine(path: Path) -> Machine:
    return parse_machine(read_text(Path(path), "task machine file", TaskFileError), str(path))


def shipped_machine_text(task: str) -> str:
    """The TOML shipped for ``task`` (package data ``tasks/data/TASK.toml``)."""
    return resources.files("handloom.tasks").joinpath("data", f"{task}.toml").read_text("utf-8")


def shipped_machine(task: str) -> Machine:
    return parse_machine(shipped_machine_text(task), f"handloom/tasks/data/{task}.toml")


def _who(t: Transition) -> str:
    """The fingers a touch transition waits for, in words."""
    if not t.fingers:
        if t.count is None:
            return "every sensorised finger"
        return "one sensorised finger" if t.count == 1 else f"{t.count} sensorised fingers"
    names = ", ".join(t.fingers)
    if t.count is None or t.count >= len(t.fingers):
        return f"both {' and '.join(t.fingers)}" if len(t.fingers) == 2 else f"all of {names}"
    return f"{'one' if t.count == 1 else t.count} of {names}"


def machine_needs(machine: Machine) -> str:
    """What ``machine`` reads and moves of a hand, in words, from its own data (so what
    ``task list`` says cannot drift from what the trial checks): the fingers each touch
    transition waits for, and the motors and groups its states move."""
    waits: dict[str, list[str]] = {}  # what is waited for → the states that wait for it
    for name, state in machine.states.items():
        for t in state.next:
            if t.when == "fingers_over":
                waits.setdefault(f"{_who(t)} over the {t.threshold} threshold", []).append(name)
    said = [
        f"state {states[0]} waits for {what}"
        if len(states) == 1
        else f"states {', '.join(states)} wait for {what}"
        for what, states in waits.items()
    ]
    moved = list(dict.fromkeys(m for s in machine.states.values() for m in (*s.motors, *s.ramp)))
    motors = [m for m in moved if m not in GROUPS]
    groups = [g for g in moved if g in GROUPS and g != "all"]
    moves = [f"the motor{'s' if len(motors) > 1 else ''} {', '.join(motors)}"] if motors else []
    moves += [f"the {', '.join(groups)} motors"] if groups else []
    if moves:
        said.append(f"it moves {' and '.join(moves)}")
    return "; ".join(said)
