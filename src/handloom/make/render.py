"""Headless pictures of meshes (matplotlib's Agg backend: no display, no GPU)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import trimesh
from numpy.typing import NDArray

from handloom.files import write_bytes_atomic

Colour = tuple[float, float, float]
YELLOW: Colour = (0.96, 0.80, 0.25)  # terminal components, as in the paper
GREEN: Colour = (0.45, 0.78, 0.40)  # non-terminal components
GREY: Colour = (0.62, 0.64, 0.68)  # stock parts


def render_png(
    meshes: Sequence[tuple[trimesh.Trimesh, Colour]],
    path: Path,
    *,
    view: tuple[float, float] = (28.0, -62.0),
    size: tuple[int, int] = (900, 700),
    title: str | None = None,
) -> None:
    """Render ``meshes`` flat-shaded from ``view`` (elevation, azimuth in degrees) into a PNG."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    triangles, colours = [], []
    light = _light_direction(view)
    for mesh, colour in meshes:
        tris = mesh.triangles
        shade = 0.35 + 0.65 * np.clip(mesh.face_normals @ light, 0.0, 1.0)
        triangles.append(tris)
        colours.append(np.clip(np.outer(shade, colour), 0, 1))
    dpi = 100
    figure = plt.figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    axes = figure.add_subplot(projection="3d")
    if triangles:
        all_tris = np.vstack(triangles)
        collection = Poly3DCollection(all_tris, facecolors=np.vstack(colours), edgecolors="none")
        collection.set_antialiased(False)
        axes.add_collection3d(collection)
        lo, hi = all_tris.reshape(-1, 3).min(axis=0), all_tris.reshape(-1, 3).max(axis=0)
        _equal_axes(axes, lo, hi)
    axes.view_init(elev=view[0], azim=view[1])
    axes.set_axis_off()
    if title:
        axes.set_title(title)
    figure.subplots_adjust(0, 0, 1, 1)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None})
    plt.close(figure)
    write_bytes_atomic(path, buffer.getvalue())


def _light_direction(view: tuple[float, float]) -> NDArray[np.float64]:
    elev, azim = np.radians(view[0] + 25), np.radians(view[1] - 30)
    return np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])


def _equal_axes(axes: object, lo: NDArray[np.float64], hi: NDArray[np.float64]) -> None:
    ranges = np.maximum(hi - lo, 1.0)
    axes.set_xlim(lo[0], lo[0] + ranges[0])  # type: ignore[attr-defined]
    axes.set_ylim(lo[1], lo[1] + ranges[1])  # type: ignore[attr-defined]
    axes.set_zlim(lo[2], lo[2] + ranges[2])  # type: ignore[attr-defined]
    # Equal scale on all axes, zoomed to fill the picture.
    axes.set_box_aspect(tuple(ranges), zoom=1.25)  # type: ignore[attr-defined]
