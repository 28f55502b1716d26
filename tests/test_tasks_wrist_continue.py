"""``wrist = "continue"``: a state goes on along the wrist path an earlier state left unfinished,
at its own pace, through the same waypoints in order; a ``continue`` with nothing to go on with
is refused when the machine loads if that is known then, or fails the trial with the reason."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handloom.tasks.controller import Controller
from handloom.tasks.machine import TaskFileError, parse_machine
from handloom.tasks.tactile import Patch, TactileProcessor

# The wrist walks a → b → c → d along x (a metre a waypoint, a second a leg); a touch stops it,
# it holds half a second, then goes on at two seconds a leg.
WALK = """
task = "walk"
description = "a path paused on a touch and continued"
start = "go"
frame_rate_hz = 10.0
baseline_frames = 1
[thresholds]
touch = 50.0
[waypoints]
a = { position = [0.0, 0, 0] }
b = { position = [1.0, 0, 0] }
c = { position = [2.0, 0, 0] }
d = { position = [3.0, 0, 0] }
[states.go]
wrist = "a"
next = [{ to = "walk", when = "baseline_done" }]
[states.walk]
wrist = ["b", "c", "d"]
wrist_seconds = 1.0
next = [
  { to = "hold", when = "fingers_over", threshold = "touch", count = 1 },
  { to = "done", when = "wrist_done" },
]
[states.hold]
next = [{ to = "on", when = "after", seconds = 0.5 }]
[states.on]
wrist = "continue"
wrist_seconds = 2.0
next = [
  { to = "hold", when = "fingers_over", threshold = "touch", count = 1 },
  { to = "done", when = "wrist_done" },
]
[states.done]
end = "success"
"""


class _PathHand:
    """No motors, one sensing point touched on the frames listed; it keeps the wrist's path."""

    def __init__(self, touched_frames: set[int]) -> None:
        self.motors: list[str] = []
        self.time, self.frame, self.touched = 0.0, 0, touched_frames
        self.sent: list[tuple[float, float]] = []  # (time, x) of each pose sent

    def set_motor_goals(self, goals: dict[str, float]) -> None:
        pass

    def tactile_frame(self) -> np.ndarray:
        return np.full((1, 1), 100 if self.frame in self.touched else 0, dtype=np.uint16)

    def move_wrist(self, position: np.ndarray, quaternion: np.ndarray) -> None:
        self.sent.append((self.time, float(position[0])))


def _walk(text: str, touched_frames: set[int], seconds: float = 20.0):
    hand = _PathHand(touched_frames)
    tactile = TactileProcessor((Patch("f", (0,), (0,)),), baseline_frames=1)
    controller = Controller(parse_machine(text, "walk.toml"), hand, tactile,  # type: ignore[arg-type]
                            lambda w: (np.array(w.position), Rotation.identity()))  # fmt: skip
    while controller.outcome is None and hand.time < seconds:
        controller.tick(0.1)
        hand.frame += 1
        hand.time = hand.frame / 10
    return controller, np.array(hand.sent)


def test_a_path_paused_and_continued_goes_on_through_the_same_waypoints_to_its_end():
    controller, sent = _walk(WALK, touched_frames={16})  # half way from b to c
    assert controller.outcome == "success"
    assert [s for _, s in controller.transitions] == ["go", "walk", "hold", "on", "done"]
    x = sent[:, 1]
    assert np.all(np.diff(x) >= -1e-12)  # never back, so never to a waypoint already passed
    assert x[-1] == pytest.approx(3.0)
    entered = dict((s, t) for t, s in controller.transitions)
    held = (sent[:, 0] >= entered["hold"]) & (sent[:, 0] <= entered["on"])
    stop = x[held][0]
    assert 1.0 < stop < 2.0 and np.all(x[held] == stop)  # it held where the touch stopped it
    # On at its own pace: the rest of the leg to c in 2 s, then c → d in 2 s.
    at = dict(zip(np.round(sent[:, 0], 6), x, strict=True))
    on = entered["on"]
    assert at[round(on + 1.0, 6)] == pytest.approx(stop + (2.0 - stop) / 2)
    assert at[round(on + 2.0, 6)] == pytest.approx(2.0)
    assert at[round(on + 3.0, 6)] == pytest.approx(2.5)
    assert on + 4.0 - 1e-9 <= entered["done"] <= on + 4.1 + 1e-9  # the frame it got there


def test_a_second_pause_continues_the_continued_path():
    controller, sent = _walk(WALK, touched_frames={12, 40})
    assert [s for _, s in controller.transitions] == [
        "go", "walk", "hold", "on", "hold", "on", "done",
    ]  # fmt: skip
    assert np.all(np.diff(sent[:, 1]) >= -1e-12) and sent[-1, 1] == pytest.approx(3.0)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (  # the path is at its end when the transition is taken
            [('{ to = "done", when = "wrist_done" },\n]\n[states.hold]',
              '{ to = "on", when = "wrist_done" },\n]\n[states.hold]')],
            r"walk.toml: states.on.wrist: 'continue' has no unfinished path to go on with when "
            r"states.walk.next\[1\] enters it \(its path is at its end\)$",
        ),
        (  # a holding state between, entered only with the path done: it keeps it so
            [('{ to = "hold", when = "fingers_over", threshold = "touch", count = 1 },\n'
              '  { to = "done", when = "wrist_done" },',
              '{ to = "hold", when = "wrist_done" },'),
             ('{ to = "hold", when = "fingers_over"', '{ to = "done", when = "fingers_over"')],
            r"walk.toml: states.on.wrist: 'continue' has no unfinished path to go on with when "
            r"states.hold.next\[0\] enters it \(it holds the wrist, and every path before it "
            r"ran to its end\)$",
        ),
        ([('wrist = "continue"', 'wrist = ["continue", "d"]')],
         r"walk.toml: states.on.wrist: 'continue' stands alone, not in a list of waypoints$"),
        ([('wrist = "a"', 'wrist = "continue"')],
         r"walk.toml: states.go.wrist: the start state has no path to continue; it names the "
         r"wrist's first waypoint$"),
        ([("[waypoints]", "[waypoints]\ncontinue = { position = [0, 0, 0] }")],
         r"walk.toml: waypoints.continue: the name is taken \(wrist = 'continue'\); rename it$"),
    ],
)  # fmt: skip
def test_a_continue_with_nothing_to_go_on_with_is_refused_in_one_line(changes, message):
    text = WALK
    for old, new in changes:
        assert old in text
        text = text.replace(old, new, 1)
    with pytest.raises(TaskFileError, match=message) as refused:
        parse_machine(text, "walk.toml")
    assert "\n" not in str(refused.value)


def test_a_continue_that_finds_the_path_finished_only_in_the_trial_fails_it_with_the_reason():
    # Loaded (a touch may come before the path ends), but no touch comes: the path runs out.
    late = WALK.replace(
        '{ to = "done", when = "wrist_done" },\n]\n[states.hold]',
        '{ to = "hold", when = "after", seconds = 5.0 },\n]\n[states.hold]',
    )
    controller, _ = _walk(late, touched_frames=set())
    assert controller.outcome == "failure"
    assert controller.why == (
        "states.on.wrist: 'continue' has no unfinished path to go on with (the path before it "
        "ran to its end)"
    )


def test_the_trial_names_the_continue_state_that_failed_not_the_one_before_it():
    from handloom.tasks.trial import failed_state

    late = WALK.replace(
        '{ to = "done", when = "wrist_done" },\n]\n[states.hold]',
        '{ to = "hold", when = "after", seconds = 5.0 },\n]\n[states.hold]',
    )
    machine = parse_machine(late, "walk.toml")
    controller, _ = _walk(late, touched_frames=set())
    entered = [s for _, s in controller.transitions]
    assert entered[-2:] == ["hold", "on"]
    assert failed_state(machine, entered, controller.outcome) == "on"
    # a failing end state: the state that led into it
    failing = late.replace(
        'next = [{ to = "on", when = "after", seconds = 0.5 }]',
        'next = [{ to = "on", when = "after", seconds = 0.5 }, { to = "fail", when = "after", '
        "seconds = 1.0 }]",
    )
    ended = parse_machine(failing + '[states.fail]\nend = "failure"\n', "walk.toml")
    assert failed_state(ended, ["go", "walk", "fail"], "failure") == "walk"
    assert failed_state(machine, ["go", "walk"], None) == "walk"  # out of time
