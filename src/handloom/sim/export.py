"""A SimModel → ``sim/``: ``hand.xml`` (MJCF), ``hand.urdf`` and ``meshes/*.stl``, all or nothing.

Everything is written into a fresh folder beside the target, compiled in MuJoCo there (twice:
the first pass measures each cable's rest length and finds the parts that touch at rest), and
only then renamed into place; on any error the old folder is left as it was.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import mujoco
import trimesh

from handloom.errors import HandloomError
from handloom.files import staged_folder, write_bytes_atomic, write_text_atomic
from handloom.sim.mjcf import hull_file, mesh_file, mjcf
from handloom.sim.model import SimModel
from handloom.sim.urdf import urdf

MJCF_NAME = "hand.xml"
URDF_NAME = "hand.urdf"
MESHES = "meshes"


class SimExportError(HandloomError):
    """MuJoCo refused the model written for a design."""


def _stl(mesh: trimesh.Trimesh) -> bytes:
    data = mesh.export(file_type="stl")
    assert isinstance(data, bytes)
    return data


def _write_meshes(model: SimModel, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for body in model.bodies:
        write_bytes_atomic(folder / mesh_file(body.name), _stl(body.mesh))
        for k, hull in enumerate(body.hulls):
            write_bytes_atomic(
                folder / hull_file(body.name, k), _stl(trimesh.convex.convex_hull(hull))
            )


def _compile(path: Path) -> mujoco.MjModel:
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as problem:
        raise SimExportError(f"{path}: MuJoCo refused the model: {problem}") from None


def settle(model: SimModel, folder: Path) -> tuple[SimModel, dict[str, float]]:
    """The model with every pair of bodies that touch at rest excluded from contact (their joint
    ranges already stop them), and each tendon's rest length as MuJoCo measures it."""
    path = folder / MJCF_NAME
    write_text_atomic(path, mjcf(model))
    compiled = _compile(path)
    data = mujoco.MjData(compiled)
    mujoco.mj_forward(compiled, data)
    pairs = set()
    for contact in data.contact[: data.ncon]:
        a = compiled.body(compiled.geom_bodyid[contact.geom1]).name
        b = compiled.body(compiled.geom_bodyid[contact.geom2]).name
        pairs.add(tuple(sorted((a, b))))
    lengths = {compiled.tendon(i).name: float(data.ten_length[i]) for i in range(compiled.ntendon)}
    return replace(model, exclude=tuple(sorted(pairs))), lengths


def write_sim(model: SimModel, directory: Path) -> Path:
    """Write ``model`` into ``directory`` (replacing what was there) and return the MJCF's path."""
    directory = Path(directory)
    with staged_folder(directory) as staging:
        _write_meshes(model, staging / MESHES)
        settled, lengths = settle(model, staging)
        write_text_atomic(staging / MJCF_NAME, mjcf(settled, lengths))
        _compile(staging / MJCF_NAME)
        write_text_atomic(staging / URDF_NAME, urdf(settled))
    return directory / MJCF_NAME
