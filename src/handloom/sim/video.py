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
from collections.abc import Generator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.files import move_into_place
from handloom.sim.hand import SimHand
from handloom.sim.motion import close_and_open
from handloom.sim.readout import NoiseModel
from handloom.sim.render import camera, draw, offscreen

if TYPE_CHECKING:
    from PIL import Image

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


def check_target(path: Path, size: tuple[int, int], suffixes: tuple[str, ...] = (".mp4",)) -> None:
    """Refuse a video that could not be written, before any work is done for it."""
    width, height = size
    if path.suffix.lower() not in suffixes:
        raise VideoError(f"{path}: write the video as a {' or '.join(suffixes)} file")
    if width % 16 or height % 16 or width <= 0 or height <= 0:
        raise VideoError(f"{width} × {height}: a video's sides must be multiples of 16 pixels")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise VideoError(f"{folder}: no such folder to write the video into")


class FrameWriter:
    """Pictures (height × width × 3, uint8) → a video at ``path``: H.264 MP4 streamed through
    imageio-ffmpeg's ffmpeg, or an animated GIF (Pillow; each picture kept, palettised, until
    the end). Use as a context manager: the file is written beside its target and renamed into
    place when the block ends without an error; on an error, or with no pictures, nothing is
    left behind."""

    def __init__(self, path: Path, size: tuple[int, int], fps: int,
                 suffixes: tuple[str, ...] = (".mp4",)) -> None:  # fmt: skip
        self.path = Path(path)
        check_target(self.path, size, suffixes)
        self.size, self.fps, self.frames = size, fps, 0
        self._tmp: Path | None = None
        self._ffmpeg: Generator[None, bytes | None, None] | None = None
        self._gif: list[Image.Image] = []

    def __enter__(self) -> FrameWriter:
        folder = self.path.parent if str(self.path.parent) else Path(".")
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.stem}.", suffix=self.path.suffix,
                                   dir=folder)  # fmt: skip
        os.close(fd)
        self._tmp = Path(tmp)
        if self.path.suffix.lower() == ".mp4":
            import imageio_ffmpeg

            self._ffmpeg = imageio_ffmpeg.write_frames(
                tmp, self.size, fps=self.fps, codec="libx264", pix_fmt_out="yuv420p", quality=7,
                macro_block_size=16, ffmpeg_log_level="error",
            )  # fmt: skip
            self._ffmpeg.send(None)  # start ffmpeg
        return self

    def add(self, picture: NDArray[np.uint8]) -> None:
        if picture.shape != (self.size[1], self.size[0], 3):
            raise VideoError(f"{self.path}: a picture of {picture.shape} in a {self.size} video")
        if self._ffmpeg is not None:
            try:
                self._ffmpeg.send(np.ascontiguousarray(picture).tobytes())
            except (OSError, RuntimeError) as problem:
                raise VideoError(
                    f"{self.path}: ffmpeg could not write the video: {problem}"
                ) from None
        else:
            from PIL import Image

            self._gif.append(Image.fromarray(picture).quantize(256))
        self.frames += 1

    def __exit__(self, kind: type[BaseException] | None, *_: object) -> None:
        assert self._tmp is not None
        try:
            if self._ffmpeg is not None:
                try:
                    self._ffmpeg.close()  # waits for ffmpeg to finish the file
                except (OSError, RuntimeError):
                    if kind is None:
                        raise  # else the error that ended the block is the one to report
            if kind is None and self.frames:
                if self._gif:
                    first, *rest = self._gif
                    first.save(self._tmp, format="GIF", save_all=True, append_images=rest,
                               duration=round(1000 / self.fps), loop=0)  # fmt: skip
                move_into_place(self._tmp, self.path)
        except (OSError, RuntimeError) as problem:
            raise VideoError(f"{self.path}: the video could not be written: {problem}") from None
        finally:
            self._tmp.unlink(missing_ok=True)
            self._gif = []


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
    path = Path(path)
    check_target(path, size)
    width, height = size
    hand = SimHand.load(xml, NoiseModel(enabled=False))
    stages = close_and_open(hand, one_by_one=one_by_one, move=move, hold=hold)
    with offscreen(hand.model, width, height) as renderer, FrameWriter(path, size, fps) as out:
        view = camera(hand.model, hand.data, VIDEO_MARGIN)
        # Without shadows a frame draws in about a third of the time (CPU rendering).
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        out.add(draw(renderer, hand.data, view))
        for stage in stages:
            hand.set_motor_goals(stage.goals)
            for _ in range(max(1, round(stage.seconds * fps))):
                hand.step(1.0 / fps)
                out.add(draw(renderer, hand.data, view))
    frames = out.frames
    return Video(path, frames, frames / fps, fps, size)
