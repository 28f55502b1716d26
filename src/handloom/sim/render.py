"""Offscreen pictures of a simulated hand (no display, no GPU): Mesa's EGL through MuJoCo's
renderer. ``handloom.sim`` sets ``MUJOCO_GL=egl`` unless the environment chose another."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError


class RenderError(HandloomError):
    """MuJoCo could not draw offscreen (no EGL or OSMesa)."""


def _offscreen() -> None:
    """Draw through EGL when there is no display, even if mujoco was imported before
    ``MUJOCO_GL`` was set (it picks its GL back end on import, GLFW by default, which needs one).
    """
    if os.environ.get("DISPLAY") or os.environ.get("MUJOCO_GL", "egl") != "egl":
        return
    from mujoco.egl import GLContext
    from mujoco.rendering.classic import gl_context

    gl_context.GLContext = GLContext


def _camera(model: mujoco.MjModel, data: mujoco.MjData) -> mujoco.MjvCamera:
    """Looking down at the parts (the bodies with a mesh), from the palmar side's corner."""
    meshed = sorted({int(model.geom_bodyid[g]) for g in range(model.ngeom)
                     if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH})  # fmt: skip
    points = data.xipos[meshed] if meshed else data.xipos
    camera = mujoco.MjvCamera()
    camera.lookat[:] = points.mean(axis=0)
    span = float(np.ptp(points, axis=0).max()) if len(points) > 1 else 0.0
    camera.distance = 3.5 * max(span, 0.08)
    camera.azimuth, camera.elevation = 120.0, -45.0
    return camera


def render(data: mujoco.MjData, model: mujoco.MjModel, width: int = 640, height: int = 480
           ) -> NDArray[np.uint8]:  # fmt: skip
    """The hand as it is in ``data``, as an RGB image (height × width × 3)."""
    _offscreen()
    try:
        renderer = mujoco.Renderer(model, height, width)
    except Exception as problem:  # the GL back end's own errors carry no common type
        raise RenderError(
            f"MuJoCo cannot draw offscreen here ({problem}); set MUJOCO_GL=egl (Mesa's EGL) "
            "or MUJOCO_GL=osmesa (Debian's libosmesa6) before importing mujoco"
        ) from None
    try:
        renderer.update_scene(data, _camera(model, data))
        return np.asarray(renderer.render(), dtype=np.uint8)
    finally:
        renderer.close()


def render_png(xml: Path, png: Path, width: int = 640, height: int = 480) -> None:
    """A picture of the model in ``xml`` at rest, written to ``png``."""
    from PIL import Image

    model = mujoco.MjModel.from_xml_path(str(xml))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    Image.fromarray(render(data, model, width, height)).save(png)


def offscreen_renderer(model: mujoco.MjModel, width: int = 640, height: int = 480
                       ) -> mujoco.Renderer:  # fmt: skip
    """A renderer to draw many pictures of ``model`` offscreen (close it when done); at most
    the model's offscreen buffer (640 × 480 unless its MJCF says more)."""
    _offscreen()
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as problem:  # the GL back end's own errors carry no common type
        raise RenderError(f"MuJoCo cannot draw offscreen here ({problem})") from None
