"""A trial drawn offscreen, one picture a controller frame, into an MP4 or a GIF through the
simulation stage's video writer (:class:`handloom.sim.video.FrameWriter`: written beside its
target, renamed into place when complete)."""

from __future__ import annotations

from pathlib import Path

import mujoco

from handloom.sim.render import offscreen_renderer
from handloom.sim.video import FrameWriter, VideoError

# One picture a controller frame: 6.9 a second (the read-out's rate), played at the whole number
# of frames a second nearest it (the writer's rate is whole), 1.4% faster than real time.
FPS = 7
SIZE = (480, 352)  # width × height, multiples of 16 for H.264
FORMATS = (".mp4", ".gif")

__all__ = ["FORMATS", "FPS", "SIZE", "VideoError", "VideoRecorder"]


class VideoRecorder:
    """A trial's ``watch`` that films it. Use as a context manager around the trial: the video
    is written when the block ends without an error (nothing is left if it fails, or if the
    trial drew no frame: a hand turned away before it ran)."""

    def __init__(self, path: Path) -> None:
        self.writer = FrameWriter(Path(path), SIZE, FPS, FORMATS)
        self._renderer: mujoco.Renderer | None = None
        self.camera = mujoco.MjvCamera()
        # From the front and a little above the table, looking at the scene's origin.
        self.camera.lookat[:] = (0.0, 0.0, 0.05)
        self.camera.distance, self.camera.azimuth, self.camera.elevation = 0.45, 150.0, -20.0

    @property
    def frames(self) -> int:
        return self.writer.frames

    def __enter__(self) -> VideoRecorder:
        self.writer.__enter__()
        return self

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        if self._renderer is None:
            self._renderer = offscreen_renderer(model, *SIZE)
            # Without shadows a picture draws in about a third of the time (CPU rendering).
            self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self._renderer.update_scene(data, self.camera)
        self.writer.add(self._renderer.render())

    def __exit__(self, kind: type[BaseException] | None, *rest: object) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.writer.__exit__(kind, *rest)
