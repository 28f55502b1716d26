"""Offscreen pictures of a simulated hand (no display, no GPU): Mesa's EGL through MuJoCo's
renderer. ``handloom.sim`` sets ``MUJOCO_GL=egl`` unless the environment chose another."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.files import write_bytes_atomic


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


def _mesh_corners(model: mujoco.MjModel, data: mujoco.MjData) -> NDArray[np.float64]:
    """The corners of every mesh geom's bounding box, in the world (the parts as they are)."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    corners = []
    for g in range(model.ngeom):
        if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH:
            continue
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        local = centre + signs * half
        corners.append(data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T)
    return np.concatenate(corners) if corners else np.asarray(data.xipos, dtype=np.float64)


def camera(model: mujoco.MjModel, data: mujoco.MjData, margin: float = 1.0) -> mujoco.MjvCamera:
    """Looking down at the parts from the palmar side's corner, far enough back that the
    sphere round them fills the picture's height (times ``margin``)."""
    corners = _mesh_corners(model, data)
    low, high = corners.min(axis=0), corners.max(axis=0)
    radius = max(float(np.linalg.norm(high - low)) / 2, 0.02)
    fovy = np.radians(float(model.vis.global_.fovy))
    view = mujoco.MjvCamera()
    view.lookat[:] = (low + high) / 2
    view.distance = margin * radius / np.sin(fovy / 2)
    view.azimuth, view.elevation = 120.0, -45.0
    return view


@contextmanager
def offscreen(model: mujoco.MjModel, width: int = 640, height: int = 480
              ) -> Iterator[mujoco.Renderer]:  # fmt: skip
    """MuJoCo's renderer for ``model``, drawing offscreen, closed at the end."""
    _offscreen()
    try:
        renderer = mujoco.Renderer(model, height, width)
    except Exception as problem:  # the GL back end's own errors carry no common type
        raise RenderError(
            f"MuJoCo cannot draw offscreen here ({problem}); set MUJOCO_GL=egl (Mesa's EGL) "
            "or MUJOCO_GL=osmesa (Debian's libosmesa6) before importing mujoco"
        ) from None
    try:
        yield renderer
    finally:
        renderer.close()


def draw(renderer: mujoco.Renderer, data: mujoco.MjData, view: mujoco.MjvCamera
         ) -> NDArray[np.uint8]:  # fmt: skip
    renderer.update_scene(data, view)
    return np.asarray(renderer.render(), dtype=np.uint8)


def render(data: mujoco.MjData, model: mujoco.MjModel, width: int = 640, height: int = 480
           ) -> NDArray[np.uint8]:  # fmt: skip
    """The hand as it is in ``data``, as an RGB image (height × width × 3)."""
    with offscreen(model, width, height) as renderer:
        return draw(renderer, data, camera(model, data))


def png_bytes(image: NDArray[np.uint8]) -> bytes:
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="png")
    return buffer.getvalue()


def render_png(xml: Path, png: Path, width: int = 640, height: int = 480) -> None:
    """A picture of the model in ``xml`` at rest, written to ``png``."""
    model = mujoco.MjModel.from_xml_path(str(xml))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    write_bytes_atomic(png, png_bytes(render(data, model, width, height)))


def offscreen_renderer(model: mujoco.MjModel, width: int = 640, height: int = 480
                       ) -> mujoco.Renderer:  # fmt: skip
    """A renderer to draw many pictures of ``model`` offscreen (close it when done); at most
    the model's offscreen buffer (640 × 480 unless its MJCF says more)."""
    _offscreen()
    try:
        return mujoco.Renderer(model, height, width)
    except Exception as problem:  # the GL back end's own errors carry no common type
        raise RenderError(f"MuJoCo cannot draw offscreen here ({problem})") from None
