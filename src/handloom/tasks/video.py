"""A trial drawn offscreen, one picture every few frames: an MP4 (through imageio's ffmpeg) or
a GIF (Pillow), written atomically."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.sim.render import offscreen_renderer

FPS = 11  # one picture a controller frame


class VideoError(HandloomError):
    """A video that cannot be written (its format)."""


class VideoRecorder:
    """Pass as a trial's ``watch``; then :meth:`write`."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        if self.path.suffix.lower() not in (".mp4", ".gif"):
            raise VideoError(f"{path}: a video is .mp4 or .gif")
        self.pictures: list[NDArray[np.uint8]] = []
        self._renderer: mujoco.Renderer | None = None
        self.camera = mujoco.MjvCamera()
        # From the front and a little above the table, looking at the scene's origin.
        self.camera.lookat[:] = (0.0, 0.0, 0.05)
        self.camera.distance, self.camera.azimuth, self.camera.elevation = 0.45, 150.0, -20.0

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self._renderer is None:
            self._renderer = offscreen_renderer(model, 480, 360)
        self._renderer.update_scene(data, self.camera)
        self.pictures.append(np.asarray(self._renderer.render(), dtype=np.uint8).copy())

    def write(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=self.path.suffix,
                                   dir=self.path.parent or ".")  # fmt: skip
        os.close(fd)
        try:
            if self.path.suffix.lower() == ".gif":
                from PIL import Image

                first, *rest = [Image.fromarray(p) for p in self.pictures]
                first.save(tmp, save_all=True, append_images=rest, duration=1000 // FPS, loop=0)
            else:
                import imageio.v2 as imageio

                pictures: list[Any] = list(self.pictures)
                imageio.mimwrite(tmp, pictures, fps=FPS, macro_block_size=8)
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
