"""A short video of a simulated hand moving: every motor closing its joint and opening it again,
drawn offscreen (as :mod:`~handloom.sim.render`) and encoded as H.264 MP4 by the ffmpeg that
``imageio-ffmpeg`` ships (no system ffmpeg needed).

The camera is set once, from the hand at rest, a little farther back than a still's, so the
fingers stay in the picture as they close. The file is written beside its target and renamed
into place only when ffmpeg has finished it.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import mujoco

from handloom.errors import HandloomError
from handloom.sim.hand import SimHand
from handloom.sim.motion import close_and_open
from handloom.sim.readout import NoiseModel
from handloom.sim.render import camera, draw, offscreen

VIDEO_MARGIN = 1.15  # the camera's distance over a still's: room for closing fingers


class VideoError(HandloomError):
    """A video cannot be written: a bad file name, or ffmpeg failed."""


@dataclass(frozen=True)
class Video:
    path: Path
    frames: int
    seconds: float  # simulated, = frames / fps: the video plays in real time
    fps: int
    size: tuple[int, int]  # width × height


def check_target(path: Path, size: tuple[int, int]) -> None:
    """Refuse a video that could not be written, before any work is done for it."""
    width, height = size
    if path.suffix.lower() != ".mp4":
        raise VideoError(f"{path}: write the video as a .mp4 file")
    if width % 16 or height % 16 or width <= 0 or height <= 0:
        raise VideoError(f"{width} × {height}: a video's sides must be multiples of 16 pixels")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise VideoError(f"{folder}: no such folder to write the video into")


def write_video(
    xml: Path,
    path: Path,
    *,
    fps: int = 30,
    size: tuple[int, int] = (640, 480),
    one_by_one: bool = False,
    move: float = 0.8,
    hold: float = 0.4,
) -> Video:
    """Simulate the hand in ``xml`` closing and opening (all motors together, or each alone
    after the other) and write it to ``path`` (.mp4), one frame every 1/``fps`` simulated s."""
    import imageio_ffmpeg

    path = Path(path)
    check_target(path, size)
    width, height = size
    hand = SimHand.load(xml, NoiseModel(enabled=False))
    stages = close_and_open(hand, one_by_one=one_by_one, move=move, hold=hold)
    folder = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".mp4", dir=folder)
    os.close(fd)
    frames = 0
    try:
        with offscreen(hand.model, width, height) as renderer:
            view = camera(hand.model, hand.data, VIDEO_MARGIN)
            # Without shadows a frame draws in about a third of the time (CPU rendering).
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
            writer = imageio_ffmpeg.write_frames(
                tmp, size, fps=fps, codec="libx264", pix_fmt_out="yuv420p", quality=7,
                macro_block_size=16, ffmpeg_log_level="error",
            )  # fmt: skip
            writer.send(None)  # start ffmpeg
            try:
                writer.send(draw(renderer, hand.data, view))
                frames += 1
                for stage in stages:
                    hand.set_motor_goals(stage.goals)
                    for _ in range(max(1, round(stage.seconds * fps))):
                        hand.step(1.0 / fps)
                        writer.send(draw(renderer, hand.data, view))
                        frames += 1
            finally:
                writer.close()
        os.replace(tmp, path)
    except (OSError, RuntimeError) as problem:
        Path(tmp).unlink(missing_ok=True)
        raise VideoError(f"{path}: ffmpeg could not write the video: {problem}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Video(path, frames, frames / fps, fps, size)
