"""A cover with no sensing stitches is a plain cover (a glove without sensing): it is knitted,
listed and simulated without touch sensors, and a task that reads its finger is refused with the
reason, before any state runs. The egg hand with its two inner covers made plain, as a user
would make it."""

from __future__ import annotations

import csv
import json

import mujoco

from cli_helpers import run

PLAIN = ("finger2", "finger3")


def test_a_plain_cover_builds_simulates_and_a_task_that_reads_it_is_refused(tmp_path):
    design = tmp_path / "egg.json"
    run("example", "egg", "-o", design)
    for cover in PLAIN:
        assert f"cover {cover}: 0 sensing stitch(es)" in run(
            "sensors", design, "deselect", cover, "--all"
        )
    out = tmp_path / "egg"
    printed = run("build", design, "-o", out, "--no-pictures")
    assert "4 sensor cover(s), 12 sensing points (run on the virtual machine)" in printed

    mapping = json.loads((out / "sensor_map.json").read_text())
    assert {p["cover"] for p in mapping["points"]} == {"finger1", "finger4"}
    covers = {c["name"]: c for c in mapping["covers"]}
    for cover in PLAIN:
        assert covers[cover]["rows"] == [] and covers[cover]["columns"] == []
        assert covers[cover]["row_channels"] is None and covers[cover]["column_channels"] is None
    report = json.loads((out / "report.json").read_text())
    knitting = {k["cover"]: k for k in report["knitting"]}
    for cover in PLAIN:  # knitted as a plain cover, both layers run on the virtual machine
        assert knitting[cover]["sensing_points"] == 0 and knitting[cover]["rows"] == 0
        assert knitting[cover]["virtual_machine"]["rows"]["yarn_loops"] > 1000
        for layer in ("rows", "columns"):
            program = (out / "knit" / f"{cover}-{layer}.k").read_text()
            assert "inhook 1" in program and "inhook 2" not in program  # the yarn alone
    with (out / "bom.csv").open() as handle:
        notes = {r["item"]: r["notes"] for r in csv.DictReader(handle)}
    assert "plain: no sensing stitches" in notes["sensor cover finger2"]
    assert "6 sensing points" in notes["sensor cover finger1"]

    model = mujoco.MjModel.from_xml_path(str(out / "sim" / "hand.xml"))
    sites = [n for i in range(model.nsensor) if (n := model.sensor(i).name).startswith("touch-")]
    channels = {(p["row_channel"], p["column_channel"]) for p in mapping["points"]}
    # a site (or a pair, over a joint) at each of the sensing covers' points, none for the plain
    assert {n.split("-on-")[0] for n in sites} == {f"touch-r{r}-c{c}" for r, c in channels}
    assert len(channels) == 12

    verdicts = json.loads(run("task", "run", "egg", out, "--json"))["verdicts"]
    refused = verdicts[0]
    assert not refused["success"] and refused["states"] == []
    assert refused["failed_state"] is None  # no state ran, so none failed
    assert refused["refused"] == (
        "state close reads the fingers finger2, finger3 (finger2, finger3: a cover with no "
        "sensing stitches); the hand's sensorised fingers are finger1, finger4"
    )
    assert refused["why"] == f"unfit hand: {refused['refused']}"
