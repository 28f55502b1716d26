"""``handloom sim video`` writes a real video of the hand closing and opening: ffmpeg (the one
imageio-ffmpeg ships) decodes it to the frames, size and rate it says, and the frames show the
fingers moving and coming back."""

from __future__ import annotations

import imageio_ffmpeg
import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import ROOT
from handloom.cli import app
from handloom.sim.video import VideoError, write_video
from sim_hands import exported

runner = CliRunner()
WIDTH, HEIGHT, FPS = 160, 128, 10


def _decode(path):
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(HEIGHT, WIDTH, 3) for f in reader]
    return meta, np.array(frames, dtype=float)


def test_the_video_decodes_to_its_frames_and_shows_the_fingers_moving(tmp_path):
    xml = exported("egg").xml
    video = tmp_path / "egg.mp4"
    result = runner.invoke(app, ["sim", "video", str(xml), "-o", str(video), "--fps", str(FPS),
                                 "--width", str(WIDTH), "--height", str(HEIGHT)])  # fmt: skip
    assert result.exit_code == 0, result.output
    meta, frames = _decode(video)
    assert tuple(meta["size"]) == (WIDTH, HEIGHT) and meta["fps"] == FPS
    assert meta["codec"] == "h264"
    counted, seconds = imageio_ffmpeg.count_frames_and_secs(str(video))
    # rest 0.4 s, close 0.8 + hold 0.4, open 0.8 + hold 0.4: 28 frames after the first
    assert counted == len(frames) == 29
    assert f"video: 29 frames, {seconds:.1f} s at {FPS} fps, {WIDTH} × {HEIGHT}" in result.output
    # against the hand settled at rest (0.4 s in: the cables' pretension sets it first)
    settled = frames[int(0.4 * FPS)]
    change = np.abs(frames - settled).mean(axis=(1, 2, 3))
    closed = int(np.argmax(change))
    assert 5 < closed < 20, change  # the fingers close in the middle of it
    assert change[closed] > 4 * max(change[-1], 0.3), change  # and open again at the end
    assert list((tmp_path).iterdir()) == [video]  # no temporary file left


def test_sim_export_films_a_design_and_refuses_a_bad_video_before_any_work(tmp_path):
    egg = ROOT / "examples" / "egg.json"
    bad = runner.invoke(app, ["sim", "export", str(egg), "-o", str(tmp_path / "sim"),
                              "--video", str(tmp_path / "hand.avi")])  # fmt: skip
    assert bad.exit_code == 1 and "write the video as a .mp4 file" in bad.output
    assert not (tmp_path / "sim").exists()
    with pytest.raises(VideoError, match="multiples of 16"):
        write_video(exported("egg").xml, tmp_path / "x.mp4", size=(100, 480))
    with pytest.raises(VideoError, match="no such folder"):
        write_video(exported("egg").xml, tmp_path / "nowhere" / "x.mp4")
    assert list(tmp_path.iterdir()) == []
