"""Is a printed part printable? Watertight, manifold, consistently wound, positive volume, one
body, walls no thinner than the minimum, and it fits the printer laid flat.

The surface checks are made on the mesh as its STL file holds it, laid as it is written: float32
positions, and the vertices at one position joined into one, as any reader (a slicer) joins
them. A solid's own mesh keeps apart the vertices where its surface touches itself (two walls
meeting along an edge or at a point), so it is closed there while the file is not: such an
edge is shared by four faces once read back.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
from dataclasses import dataclass
from itertools import combinations

import manifold3d
import numpy as np
import trimesh
from numpy.typing import NDArray

from handloom.parts.dimensions import DIMENSIONS, Printer
from handloom.parts.frames import Matrix

INTERSECTION_TOLERANCE = 1e-3  # mm³: booleans of touching faces leave round-off


@dataclass(frozen=True)
class Orientation:
    """How a part lies on the bed: ``transform`` maps the hand's frame to the printer's, with
    the part on z = 0 and within the build volume; ``size`` is its extent there."""

    transform: Matrix
    size: tuple[float, float, float]
    on_largest_face: bool = True  # False: stood on a smaller face, the flat pose does not fit


@dataclass(frozen=True)
class PartReport:
    name: str
    watertight: bool
    winding_consistent: bool
    is_volume: bool
    volume: float  # mm³
    bodies: int  # closed shells, as trimesh counts them: a sealed void inside is a shell too
    voids: tuple[float, ...]  # mm³ of each sealed void (a shell of negative volume)
    min_wall: float  # mm, the thinnest wall the samples found
    orientation: Orientation | None
    shared_edges: int = 0  # edges of the written surface in more than two faces
    open_edges: int = 0  # edges of the written surface in one face only

    @property
    def problems(self) -> list[str]:
        found = []
        if not self.watertight:
            where = []
            if self.shared_edges:
                where.append(
                    f"{self.shared_edges} edge(s) shared by more than two faces, where the "
                    "surface touches itself along an edge"
                )
            if self.open_edges:
                where.append(f"{self.open_edges} edge(s) on one face only, a hole in it")
            found.append(
                "not watertight: not a closed 2-manifold as its STL holds it"
                + (f" ({'; '.join(where)})" if where else "")
            )
        if not self.winding_consistent:
            found.append("inconsistent winding")
        if not self.is_volume and self.watertight:  # an open surface is said above
            found.append("not a closed volume")
        if self.volume <= 0:
            found.append(f"volume {self.volume:.3g} mm³ is not positive")
        if self.voids:
            found.append(
                f"{len(self.voids)} sealed void(s) inside ({sum(self.voids):.3g} mm³): a hollow "
                "with no opening, which traps support material and counts as a second shell"
            )
        if self.bodies - len(self.voids) != 1:
            found.append(f"{self.bodies - len(self.voids)} separate bodies, not one")
        if self.min_wall < DIMENSIONS.min_wall:
            found.append(f"a wall {self.min_wall:.2f} mm thin (minimum {DIMENSIONS.min_wall} mm)")
        if self.orientation is None:
            found.append("does not fit the printer in any flat orientation")
        return found


def as_written(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """``mesh`` as read back from its STL file: float32 positions, coincident vertices joined."""
    data = mesh.export(file_type="stl")
    assert isinstance(data, bytes)
    loaded = trimesh.exchange.stl.load_stl(io.BytesIO(data))
    return trimesh.Trimesh(vertices=loaded["vertices"], faces=loaded["faces"], process=True)


def edge_uses(mesh: trimesh.Trimesh) -> tuple[int, int]:
    """How many edges of ``mesh`` are in more than two faces, and how many in one only."""
    _, uses = np.unique(mesh.edges_sorted, axis=0, return_counts=True)
    return int((uses > 2).sum()), int((uses == 1).sum())


# Each part checked in this process, by its name, printer, solid and mesh (their bytes): a
# part built again unchanged (another build of the hand, the Studio's next export) has the
# same report, and its wall sampling casts thousands of rays (seconds a part).
_REPORTS: dict[tuple[str, Printer, str], PartReport] = {}
REPORTS_KEPT = 512  # a few hundred bytes each: every part of many builds


def _digest(solid: manifold3d.Manifold, mesh: trimesh.Trimesh) -> str:
    own = solid.to_mesh()
    arrays = (np.asarray(own.vert_properties), np.asarray(own.tri_verts), mesh.vertices, mesh.faces)
    digest = hashlib.sha256()
    for array in arrays:
        digest.update(str((array.dtype, array.shape)).encode())
        digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()


def _own_copy(report: PartReport) -> PartReport:
    """A report of its own: its orientation's transform is an array, which a holder could change."""
    turned = report.orientation
    if turned is None:
        return report
    return dataclasses.replace(
        report, orientation=dataclasses.replace(turned, transform=turned.transform.copy())
    )


def check_part(
    name: str, solid: manifold3d.Manifold, mesh: trimesh.Trimesh, printer: Printer
) -> PartReport:
    key = (name, printer, _digest(solid, mesh))
    if key not in _REPORTS:
        _REPORTS[key] = _checked_part(name, solid, mesh, printer)
        while len(_REPORTS) > REPORTS_KEPT:
            _REPORTS.pop(next(iter(_REPORTS)), None)  # (gone already if another thread took it)
    return _own_copy(_REPORTS[key])


def _checked_part(
    name: str, solid: manifold3d.Manifold, mesh: trimesh.Trimesh, printer: Printer
) -> PartReport:
    shells = [float(b.volume()) for b in solid.decompose()]
    shells = [v for v in shells if abs(v) > INTERSECTION_TOLERANCE]  # booleans' round-off
    orientation = lay_flat(mesh, printer)
    laid = mesh.copy()
    if orientation is not None:  # as the build writes it
        laid.apply_transform(orientation.transform)
    written = as_written(laid)
    shared, open_ = edge_uses(written)
    return PartReport(
        name=name,
        watertight=bool(written.is_watertight),
        winding_consistent=bool(written.is_winding_consistent),
        is_volume=bool(written.is_volume),
        volume=float(solid.volume()),
        bodies=len(shells),
        voids=tuple(-v for v in shells if v < 0),
        min_wall=wall_thickness(mesh),
        orientation=orientation,
        shared_edges=shared,
        open_edges=open_,
    )


THIN_AREA = 3.0  # mm²: a wall counts once it is thin over at least this much surface
OPPOSED = np.cos(np.radians(45))  # a wall's two faces are within 45° of facing apart


def wall_thickness(mesh: trimesh.Trimesh, density: float = 0.5, seed: int = 0) -> float:
    """The thinnest wall of the part, in mm, that covers at least ``THIN_AREA`` of its surface.

    Points are sampled evenly over the surface (``density`` per mm², at least 2,000); from each,
    a ray goes inward along the normal to where it leaves the material, through a face turned
    within 45° of the opposite way (else it crossed a corner, not a wall). The wedge-shaped rim
    where a hole meets a surface at a slant is thin only along a narrow band; a wall is thin
    over an area, so the reported value is the thickness below which ``THIN_AREA`` of surface
    lies.
    """
    count = int(min(20000, max(2000, mesh.area * density)))
    points, faces = trimesh.sample.sample_surface(mesh, count, seed=seed)
    normals = mesh.face_normals[faces]
    origins = points - normals * 1e-4
    intersector = trimesh.ray.ray_triangle.RayMeshIntersector(mesh)
    # Degenerate sliver triangles make trimesh divide by zero; those rays just miss them.
    with np.errstate(divide="ignore", invalid="ignore"):
        locations, ray_index, hit = intersector.intersects_location(
            origins, -normals, multiple_hits=False
        )
    # A wall has two faces that face away from each other; a ray that leaves through a face at
    # a steep angle has crossed a corner (an acute one, after a bend), not a wall.
    opposed = np.einsum("ij,ij->i", normals[ray_index], mesh.face_normals[hit]) < -OPPOSED
    locations, ray_index = locations[opposed], ray_index[opposed]
    if len(ray_index) == 0:
        return float("inf")
    distances = np.sort(np.linalg.norm(locations - points[ray_index], axis=1))
    per_sample = mesh.area / count
    k = min(len(distances) - 1, int(np.ceil(THIN_AREA / per_sample)) - 1)
    return float(distances[k])


def lay_flat(mesh: trimesh.Trimesh, printer: Printer, candidates: int = 12) -> Orientation | None:
    """The orientation with the part's largest flat hull face on the bed that fits the printer
    (trying the larger faces first, each turned to its smallest footprint)."""
    hull = mesh.convex_hull
    order = (
        np.argsort(-hull.facets_area)[:candidates] if len(hull.facets) else np.array([], dtype=int)
    )
    normals = (
        [hull.facets_normal[i] for i in order]
        + [np.array(v) for v in np.eye(3)]
        + [-np.eye(3)[i] for i in range(3)]
    )
    volume = np.array(printer.build_volume)
    for rank, normal in enumerate(normals):
        down = trimesh.geometry.align_vectors(normal, [0.0, 0.0, -1.0])
        points = trimesh.transform_points(hull.vertices, down)
        to_2d, _ = trimesh.bounds.oriented_bounds_2D(points[:, :2])
        turn = np.eye(4)
        turn[:2, :2], turn[:2, 3] = to_2d[:2, :2], to_2d[:2, 2]
        placed = trimesh.transform_points(points, turn)
        lo = placed.min(axis=0)
        size = placed.max(axis=0) - lo
        if size[0] < size[1]:  # the long side along the printer's long axis
            swap = trimesh.transformations.rotation_matrix(np.pi / 2, [0, 0, 1])
            turn = swap @ turn
            placed = trimesh.transform_points(points, turn)
            lo = placed.min(axis=0)
            size = placed.max(axis=0) - lo
        if np.all(size <= volume + 1e-9):
            transform = trimesh.transformations.translation_matrix(-lo) @ turn @ down
            largest = rank == 0 or (
                len(order) > 0
                and rank < len(order)
                and np.isclose(hull.facets_area[order[rank]], hull.facets_area[order[0]])
            )
            return Orientation(
                transform, (float(size[0]), float(size[1]), float(size[2])), bool(largest)
            )
    return None


def intersections(
    solids: dict[str, manifold3d.Manifold],
) -> list[tuple[str, str, float]]:
    """Pairs of solids that overlap, with the overlap volume (mm³)."""
    boxes = {name: np.array(s.bounding_box()) for name, s in solids.items()}
    found = []
    for a, b in combinations(solids, 2):
        lo = np.maximum(boxes[a][:3], boxes[b][:3])
        hi = np.minimum(boxes[a][3:], boxes[b][3:])
        if np.any(lo >= hi):
            continue
        volume = float((solids[a] ^ solids[b]).volume())
        if volume > INTERSECTION_TOLERANCE:
            found.append((a, b, volume))
    return found


def points_outside_cells(
    points: NDArray[np.float64], cells: list[NDArray[np.float64]], tolerance: float
) -> int:
    """How many points lie in none of the cells (each an (8, 3) hexahedron with planar faces)."""
    from handloom.parts.cage import inside_cell

    inside = np.zeros(len(points), dtype=bool)
    for corners in cells:
        inside |= inside_cell(corners, points, tolerance)
    return int((~inside).sum())
