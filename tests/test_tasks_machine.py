"""Controllers as data: the shipped machines load, and a malformed one gets an error that names
the file, the field and the problem."""

from __future__ import annotations

import re

import numpy as np
import pytest

from handloom.tasks.machine import (
    TaskFileError,
    hand_turn,
    machine_needs,
    parse_machine,
    shipped_machine_text,
)
from handloom.tasks.registry import tasks

GOOD = """
task = "t"
description = "d"
start = "a"
frame_rate_hz = 10.0
[thresholds]
grip = 20.0
[waypoints]
home = { position = [0, 0, 0.1] }
[states.a]
wrist = "home"
ramp = { flex = 0.5 }
next = [{ to = "b", when = "fingers_over", threshold = "grip", count = 1 }]
[states.b]
end = "success"
"""


@pytest.mark.parametrize("name", sorted(tasks()))
def test_every_shipped_machine_loads(name):
    machine = tasks()[name].machine()
    assert machine.task == name
    assert machine.states[machine.start].wrist


def test_a_good_machine_parses_into_its_states_and_transitions():
    machine = parse_machine(GOOD, "t.toml")
    assert machine.states["a"].ramp == {"flex": 0.5}
    assert machine.states["a"].next[0].threshold == "grip"
    assert machine.states["a"].wrist == ("home",)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (('to = "b"', 'to = "c"'), r"t.toml: states.a.next\[0\].to: 'c' is not a state"),
        (
            ('threshold = "grip"', 'threshold = "grap"'),
            r"states.a.next\[0\].threshold: 'grap' is not one of the thresholds \['grip'\]",
        ),
        (('wrist = "home"', 'wrist = "hom"'), r"states.a.wrist: 'hom' is not in \[waypoints\]"),
        (
            ('when = "fingers_over"', 'when = "finger_over"'),
            r"states.a.next.0.when: Input should be",
        ),
        (("frame_rate_hz = 10.0", "frame_rate_hz = -1"), r"frame_rate_hz: Input should be greater"),
        (("ramp = {", "rampe = {"), r"states.a.rampe: Extra inputs are not permitted"),
        (('end = "success"', 'end = "failure"'), r"no success end state can be reached"),
        (('start = "a"', 'start = "b"'), r"states.a: cannot be reached from 'b'"),
        (("[states.b]", "[states.b\n"), r"t.toml: not valid TOML"),
        ((', threshold = "grip"', ""), r"'fingers_over' needs a threshold"),
    ],
)
def test_a_malformed_machine_is_refused_with_the_field_named(change, message):
    old, new = change
    assert old in GOOD
    with pytest.raises(TaskFileError, match=message):
        parse_machine(GOOD.replace(old, new, 1), "t.toml")


def test_the_shipped_egg_machine_is_a_file_a_user_can_copy_and_change():
    text = shipped_machine_text("egg")
    changed = parse_machine(re.sub(r"(?m)^grasp = [\d.]+", "grasp = 30.0", text), "mine.toml")
    assert changed.thresholds["grasp"] == 30.0


def test_what_a_task_needs_is_read_from_its_machine_so_a_changed_machine_changes_it():
    text = shipped_machine_text("egg")
    said = machine_needs(parse_machine(text, "egg.toml"))
    assert said == (
        "state close waits for both finger2 and finger3 over the grasp threshold; "
        "state close waits for one of finger2, finger3 over the firm threshold; "
        "it moves the motors k3, k5, j10, j14"
    )
    three = text.replace(
        'count = 2, fingers = ["finger2", "finger3"] }',
        'count = 3, fingers = ["finger1", "finger2", "finger3", "finger4"] }',
    )
    assert three != text
    assert machine_needs(parse_machine(three, "mine.toml")).startswith(
        "state close waits for 3 of finger1, finger2, finger3, finger4 over the grasp threshold"
    )
    assert tasks()["egg"].needs.endswith(said)


def test_each_task_states_its_random_ranges_and_a_machine_file_may_set_its_own():
    from handloom.tasks.scene import SceneRangeError, scene_ranges

    for name in tasks():
        ranges = scene_ranges(name)
        assert "noise_scale" in ranges and all(lo <= hi for lo, hi in ranges.values())
    mine = scene_ranges("egg", {"egg_mass_kg": (0.05, 0.05)})
    assert mine["egg_mass_kg"] == (0.05, 0.05)
    assert mine["friction"] == scene_ranges("egg")["friction"]  # the rest: the task's own
    with pytest.raises(SceneRangeError, match="scene: egg_colour is not drawn by this task"):
        scene_ranges("egg", {"egg_colour": (0.0, 1.0)})


def test_a_range_upside_down_is_refused_with_its_name():
    text = shipped_machine_text("egg").replace(
        "egg_mass_kg = [0.044, 0.078]", "egg_mass_kg = [0.078, 0.044]"
    )
    with pytest.raises(TaskFileError, match=r"scene\.egg_mass_kg: its low end 0.078 is above"):
        parse_machine(text, "mine.toml")


def test_task_list_shows_each_tasks_ranges():
    import json

    from typer.testing import CliRunner

    from handloom.cli import app

    result = CliRunner().invoke(app, ["task", "list", "--json"])
    assert result.exit_code == 0, result.output
    listed = {t["task"]: t for t in json.loads(result.stdout)}
    assert listed["egg"]["scene_ranges"]["egg_mass_kg"] == [0.044, 0.078]
    assert listed["water_bottle"]["scene_ranges"]["friction"] == [0.35, 0.65]


ARC = """
[arcs.round]
position = [0.0, 0.0, 0.1]
pivot_m = [0.004, 0.0, 0.0]
turn_deg = [-90, 0, 0]
wrist_deg = [-40, 0, 90]
"""


def test_an_arc_is_a_waypoint_a_wrist_angle_turned_about_its_pivot():
    machine = parse_machine(GOOD + ARC, "t.toml")
    assert {"home", "round_-40", "round_0", "round_90"} <= set(machine.waypoints)
    for angle in (-40, 0, 90):
        waypoint = machine.waypoints[f"round_{angle}"]
        assert waypoint.wrist_deg == angle and waypoint.turn_deg == (-90, 0, 0)
        # The pivot, turned with the hand, is where the arc says, whatever the angle.
        pivot = hand_turn(waypoint.turn_deg, angle).apply([0.004, 0.0, 0.0])
        assert np.add(waypoint.position, pivot) == pytest.approx([0.0, 0.0, 0.1])
    # Pointing down, a positive wrist angle turns the hand clockwise seen from above.
    assert machine.waypoints["round_0"].position == pytest.approx((-0.004, 0.0, 0.1))
    assert machine.waypoints["round_90"].position == pytest.approx((0.0, 0.004, 0.1))


def test_an_arcs_waypoint_named_twice_is_refused_in_one_line():
    text = (GOOD + ARC).replace("home = {", "round_0 = {").replace('"home"', '"round_0"')
    with pytest.raises(TaskFileError, match=r"^t.toml: arcs.round: its waypoint 'round_0' is "
                       r"already a waypoint$"):  # fmt: skip
        parse_machine(text, "t.toml")
