"""Random designs, sensorised on every finger (``handloom random --sensors``), run a task: their
covers are the ones a designer makes with ``handloom sensors`` (the paper hands' covers come out
the same), the grid shrinks to fit the read-out, and one design runs a short real trial, filmed
through the simulation stage's video writer (MP4 decoded by ffmpeg, GIF by Pillow)."""

from __future__ import annotations

import json
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from handloom.cli import app
from handloom.design_file import ReadoutRecord, load_design
from handloom.knit.finger_covers import cover_every_finger
from handloom.knit.programs import knit_covers
from handloom.knit.sensor_map import sensor_map
from handloom.paper.sensors import PAPER_COVERS
from handloom.parts.assembly import assemble
from handloom.tasks.machine import shipped_machine_text
from handloom.tasks.video import FPS, SIZE

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
runner = CliRunner()


def _random(tmp: Path, seed: int, *extra: str) -> Path:
    path = tmp / f"random-{seed}.json"
    result = runner.invoke(app, ["random", "-o", str(path), "--seed", str(seed), "--size", "12",
                                 "--sensors", *extra])  # fmt: skip
    assert result.exit_code == 0, result.output
    return path


@pytest.fixture(scope="module")
def three_fingers(tmp_path_factory):
    """Random design 5 (size 12): three fingers, k2-t7, n6-t8 and k5-t9 (a knuckle and a tip)."""
    return _random(tmp_path_factory.mktemp("random"), 5)


def test_every_fingertip_gets_a_cover_from_its_first_part_with_a_palmar_grid(three_fingers):
    design, record = load_design(three_fingers)
    assert record.sensors is not None
    covers = record.sensors.covers
    tips = sorted(n.name for n in design.fingertips())
    assert sorted(c.end for c in covers) == tips and len(tips) == 3
    assembly = assemble(design)
    knitted = knit_covers(assembly, None, record.sensors)
    mapping = sensor_map(assembly, knitted, record.sensors.readout)
    for cover, knit in zip(covers, knitted, strict=True):
        assert cover.sides == ("left", "palmar", "right", "tip") and cover.gauge == (55.0, 80.0)
        assert len(knit.matrix.points) == 6  # the 3 × 2 grid, no point not asked for
        assert {knit.mesh.stitch_at(*s).side for s in cover.sensing} == {"palmar"}
        # each finger is its tip alone: the cover starts on its knuckle, more than a tip's cap
        tip, start = design.node(cover.end), design.node(cover.start)
        assert tip.parent == start.id and design.is_palm_part(start)
    assert len(mapping["points"]) == 18
    assert {p["cover"] for p in mapping["points"]} == {"finger1", "finger2", "finger3"}


def test_on_the_paper_hands_the_covers_start_where_the_paper_starts_them():
    for hand in ("egg", "scissors"):
        design, _ = load_design(EXAMPLES / f"{hand}.json")
        made = cover_every_finger(assemble(design))
        paper = {c.start for c in PAPER_COVERS[hand]}
        assert paper <= {c.start for c in made.covers}, hand  # egg: all four; scissors: thumb


def test_the_grid_shrinks_until_the_read_out_holds_every_cover(three_fingers):
    design, _ = load_design(three_fingers)
    small = cover_every_finger(assemble(design), readout=ReadoutRecord(rows=4, columns=4))
    assert [len(c.sensing) for c in small.covers] == [1, 1, 1]  # 3 covers, 4 channels each way
    result = runner.invoke(app, ["random", "-o", str(three_fingers.parent / "x.json"),
                                 "--sensors", "--sensor-grid", "3by2"])  # fmt: skip
    assert result.exit_code == 1 and "--sensor-grid must be rows x columns" in result.output
    assert not (three_fingers.parent / "x.json").exists()


def test_a_random_design_without_a_fingertip_is_refused_with_the_reason(tmp_path):
    path = tmp_path / "capped.json"
    result = runner.invoke(app, ["random", "-o", str(path), "--seed", "11", "--size", "12",
                                 "--sensors"])  # fmt: skip
    assert result.exit_code == 1
    assert "seed 11: the design has no fingertips, so there is no finger to cover" in result.output
    assert not path.exists()


@pytest.fixture(scope="module")
def short_machine(tmp_path_factory):
    """The wing screw's machine stopped after 1 s (11 frames): a trial of seconds."""
    text = shipped_machine_text("wing_screw")
    assert "time_limit_s = 60.0" in text
    path = tmp_path_factory.mktemp("machine") / "short.toml"
    path.write_text(text.replace("time_limit_s = 60.0", "time_limit_s = 1.0"), encoding="utf-8")
    return path


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_a_random_sensorised_design_runs_a_short_filmed_trial(
    three_fingers, short_machine, tmp_path, suffix
):
    video = tmp_path / f"trial{suffix}"
    result = runner.invoke(app, ["task", "run", "wing_screw", str(three_fingers), "--machine",
                                 str(short_machine), "--video", str(video), "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    verdict = json.loads(result.stdout)["verdicts"][0]
    assert not verdict["success"] and "out of time (1.0 s)" in verdict["why"]
    assert verdict["states"][0] == "zero" and 1.0 <= verdict["simulated_s"] < 1.2
    # one picture a frame: at the first frame's arrival (its transfer) + k / 6.9 s, until 1 s
    frames = 8  # k = 0…7, the last at 1.10 s
    if suffix == ".mp4":
        reader = imageio_ffmpeg.read_frames(str(video))
        meta = next(reader)
        assert tuple(meta["size"]) == SIZE and meta["fps"] == FPS and meta["codec"] == "h264"
        pictures = [np.frombuffer(f, dtype=np.uint8) for f in reader]
        assert len(pictures) == frames
        assert np.std(pictures[0]) > 5  # a picture of something, not a blank
    else:
        with Image.open(video) as gif:
            assert gif.size == SIZE
            # Pillow merges identical pictures into one longer one: the time is what counts
            durations = []
            for k in range(gif.n_frames):
                gif.seek(k)
                durations.append(gif.info["duration"])
        # a GIF keeps hundredths of a second: each picture within half of one of its time
        assert abs(sum(durations) - frames * 1000 / FPS) < frames * 5
    assert sorted(p.name for p in tmp_path.iterdir()) == [video.name]  # no temporary file
    assert video.stat().st_mode & 0o044  # readable like any file written here, not private


def test_a_bad_video_is_refused_before_any_work_and_a_refused_hand_films_nothing(
    three_fingers, tmp_path
):
    bad = runner.invoke(app, ["task", "run", "wing_screw", str(three_fingers), "--video",
                              str(tmp_path / "trial.avi")])  # fmt: skip
    assert bad.exit_code == 1 and "write the video as a .mp4 or .gif file" in bad.output
    assert "building the simulation" not in bad.output
    refused = runner.invoke(app, ["task", "run", "egg", str(three_fingers), "--video",
                                  str(tmp_path / "egg.mp4")])  # fmt: skip
    assert refused.exit_code == 0, refused.output
    assert "unfit hand" in refused.output and "no video written" in refused.output
    assert list(tmp_path.iterdir()) == []
