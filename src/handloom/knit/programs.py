"""The knitting stage: a design's sensor covers → stitch meshes, sensing matrices, and the
machine programs (knitout and DAT) of both layers of each cover."""

from __future__ import annotations

import dataclasses
import hashlib
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

from handloom.design_file import CoverRecord, SensorsRecord
from handloom.errors import HandloomError
from handloom.knit.cover import Array, CoverError, CoverSpec, Pattern, knit_points, unfold
from handloom.knit.dat import encode
from handloom.knit.knitout import TAIL_STITCHES, KnitSettings, Layer, knitout
from handloom.knit.sensor_matrix import SensorMatrix, sensor_matrix
from handloom.knit.shaping import EDGES
from handloom.knit.stitch_mesh import Gauge, StitchMesh, stitch_mesh
from handloom.knit.virtual_machine import MachineRun, run_on_machine
from handloom.parts.assembly import Assembly
from handloom.shape.control_points import Shape

LAYERS: tuple[Layer, Layer] = ("rows", "columns")


@dataclass(frozen=True)
class CoverKnit:
    record: CoverRecord
    pattern: Pattern
    mesh: StitchMesh
    matrix: SensorMatrix
    programs: dict[Layer, str]
    dat: dict[Layer, bytes]

    def file_stem(self, layer: Layer) -> str:
        return f"{self.record.name}-{layer}"


@dataclass
class KnitCache:
    """Covers made for one assembly and shape, by record, and their stitch meshes, by record
    without its sensing stitches."""

    covers: dict[str, CoverKnit] = field(default_factory=dict)
    meshes: dict[str, StitchMesh] = field(default_factory=dict)
    limit: int = 32  # covers kept (each holds its programs): the oldest go first


def cover_spec(record: CoverRecord) -> CoverSpec:
    if record.palm and (record.start or record.end):
        raise CoverError(f"cover {record.name}: give either palm cells or a finger chain")
    if not record.palm and not record.start:
        raise CoverError(f"cover {record.name}: say where it starts (a node, e.g. j7)")
    return CoverSpec(record.name, record.sides, record.start, record.end, record.palm)


def cover_mesh(assembly: Assembly, points: Array, record: CoverRecord) -> StitchMesh:
    stitches, courses = record.gauge  # the record's validator keeps these knittable
    return stitch_mesh(unfold(assembly, points, cover_spec(record)), Gauge(stitches, courses))


def knit_cover(
    assembly: Assembly,
    points: Array,
    record: CoverRecord,
    settings: KnitSettings | None = None,
    title: str = "",
    mesh: StitchMesh | None = None,
) -> CoverKnit:
    """One cover made: ``mesh``, if given, is its stitch mesh already made (it does not depend
    on the sensing stitches)."""
    mesh = cover_mesh(assembly, points, record) if mesh is None else mesh
    matrix = sensor_matrix(mesh, list(record.sensing))
    programs = {layer: knitout(mesh, matrix, layer, settings, title) for layer in LAYERS}
    dat = {layer: encode(programs[layer]) for layer in LAYERS}
    return CoverKnit(record, mesh.pattern, mesh, matrix, programs, dat)


def knit_covers(
    assembly: Assembly,
    shape: Shape | None,
    sensors: SensorsRecord | None,
    settings: KnitSettings | None = None,
    title: str = "",
    cache: KnitCache | None = None,
) -> list[CoverKnit]:
    """Every cover's pattern, stitch mesh, sensing matrix and programs. ``cache`` keeps covers
    (and stitch meshes) already made for this same assembly and shape (the caller's to keep
    so), by record."""
    if sensors is None or not sensors.covers:
        return []
    names = [c.name.lower() for c in sensors.covers]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise CoverError(f"two covers are named {twice[0]}: cover names must differ")
    cache = KnitCache() if cache is None else cache
    meshes = cache.meshes
    made: list[CoverKnit] = []
    points: Array | None = None
    for cover in sensors.covers:
        key = f"{cover.model_dump_json()} {settings!r} {title}"
        if key not in cache.covers:
            points = knit_points(assembly, shape) if points is None else points
            # the stitch mesh is the same whichever stitches sense: a toggle reuses it
            fabric = f"mesh {cover.model_copy(update={'sensing': ()}).model_dump_json()}"
            if fabric not in meshes:
                meshes[fabric] = cover_mesh(assembly, points, cover)
            cache.covers[key] = knit_cover(assembly, points, cover, settings, title, meshes[fabric])
            while len(cache.covers) > cache.limit:
                del cache.covers[next(iter(cache.covers))]
        made.append(cache.covers[key])
    return made


def expected_run(mesh: StitchMesh) -> tuple[int, int, int]:
    """What the machine must make with the yarn for this mesh: loops in all, loops from nothing
    (cast-on and increases) and loops pulled through two or more (decreases and bind-offs)."""
    courses = mesh.courses
    increases = mesh.counts()["increase"]
    decreases = mesh.counts()["decrease"]  # fan-ins, and the needle a bind-off chain ends on
    bound = merged_by_chains = 0
    for course in courses:
        for side in EDGES:
            if course.binds_off(side):
                dropped = -course.change(side)
                bound += dropped
                # a chain's first knit pulls through one loop, the rest through two; after the
                # course, the chain's end lands on a knitted loop, which the next knit merges
                merged_by_chains += dropped - (1 if side == course.starts_on else 0)
    last = courses[-1].count
    loops = courses[0].count + mesh.loop_count + bound + (last - 1) + TAIL_STITCHES + 1
    return loops, courses[0].count + increases, decreases + merged_by_chains + (last - 1)


def check_on_machine(
    knit: CoverKnit, runs: dict[Layer, MachineRun] | None = None
) -> dict[Layer, MachineRun]:
    """Run both layers on the virtual machine (or take ``runs`` already made); raise if it
    refuses one or if what it knits is not the stitch mesh (loop counts, shaping, a live loop
    left, loops left on needles)."""
    runs = dict(runs or {})
    for layer in LAYERS:
        name = f"{knit.file_stem(layer)}.k"
        run = runs.get(layer) or run_on_machine(knit.programs[layer], name)
        loops, from_nothing, merged = expected_run(knit.mesh)
        made = (run.yarn_loops, run.from_nothing, run.merged)
        if made != (loops, from_nothing, merged) or run.unsecured != 1 or run.left_on_needles:
            raise CoverError(
                f"{name}: the machine knits {made[0]} loops ({made[1]} from nothing, {made[2]} "
                f"merged, {run.unsecured} unsecured, {run.left_on_needles} left on needles); "
                f"the stitch mesh needs {loops} ({from_nothing}, {merged}, 1, 0)"
            )
        runs[layer] = run
    return runs


# What the machine made of each program run in this process, by the program's text: the
# interpreter is deterministic, so a program knitted again (the same cover in another build, a
# second export from the Studio) makes the same run; each takes seconds of pure Python.
# Refusals are not kept (their message names the file). The oldest go first past the limit.
_MACHINE_RUNS: dict[str, MachineRun] = {}
MACHINE_RUNS_KEPT = 256  # a few bytes each: every cover of many builds


def _program_key(program: str) -> str:
    return hashlib.sha256(program.encode("utf-8")).hexdigest()


def _copied(run: MachineRun) -> MachineRun:
    """A run of its own: its counts by carrier are a dict, which a holder could change."""
    return dataclasses.replace(run, loops_by_carrier=dict(run.loops_by_carrier))


def _kept_run(program: str) -> MachineRun | None:
    run = _MACHINE_RUNS.get(_program_key(program))
    return None if run is None else _copied(run)


def _keep_run(program: str, run: MachineRun) -> None:
    _MACHINE_RUNS[_program_key(program)] = _copied(run)
    while len(_MACHINE_RUNS) > MACHINE_RUNS_KEPT:
        oldest = next(iter(_MACHINE_RUNS))
        _MACHINE_RUNS.pop(oldest, None)  # (gone already if another thread took it)


def check_all_on_machine(
    covers: list[CoverKnit],
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, dict[Layer, MachineRun] | HandloomError]:
    """:func:`check_on_machine` for every cover, the programs run in parallel processes (the
    interpreter is pure Python) unless this process has run the same program before; a cover
    maps to its runs or to why it failed. ``progress`` hears (programs done, programs in all)
    as they finish."""
    jobs = [(k, layer) for k in covers for layer in LAYERS]
    results: dict[str, dict[Layer, MachineRun] | HandloomError] = {}
    runs: dict[str, dict[Layer, MachineRun]] = {k.record.name: {} for k in covers}
    failed: dict[str, HandloomError] = {}
    to_run: list[tuple[CoverKnit, Layer]] = []
    for knit, layer in jobs:
        kept = _kept_run(knit.programs[layer])
        if kept is None:
            to_run.append((knit, layer))
        else:
            runs[knit.record.name][layer] = kept
    known = len(jobs) - len(to_run)
    if progress is not None and known:
        progress(known, len(jobs))
    if to_run:
        workers = workers or min(len(to_run), os.cpu_count() or 1)
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {
                pool.submit(run_on_machine, k.programs[side], f"{k.file_stem(side)}.k"): (k, side)
                for k, side in to_run
            }
            for done, future in enumerate(as_completed(futures), start=known + 1):
                knit, layer = futures[future]
                if progress is not None:
                    progress(done, len(jobs))
                try:
                    run = future.result()
                except HandloomError as error:
                    failed.setdefault(knit.record.name, error)
                else:
                    runs[knit.record.name][layer] = run
                    _keep_run(knit.programs[layer], run)
    for knit in covers:
        name = knit.record.name
        if name in failed:
            results[name] = failed[name]
            continue
        try:
            results[name] = check_on_machine(knit, runs[name])
        except HandloomError as error:
            results[name] = error
    return results
