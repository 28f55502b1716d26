"""Benchmark the simulation stage; prints JSON.

For each paper hand (its shipped file): the export's time with an empty collision cache and
with a warm one (median of repeats); then MuJoCo's steps per second while every motor closes
its joint on fixed balls, for our model (convex pieces per cage cell) and, in the same run,
for the same tree with one box per body and the same contacts (the issue asks ours to be at
least half that speed), with the real-time factor and the contacts each finger makes on the
balls at the end.

The object is placed from the fingers' own closing: the hand first closes with nothing in the
way, points on its convex pieces are sampled along the motion, and a ball is one that clears
the whole hand at rest by CLEARANCE yet takes at least DEPTH out of a finger's sweep (so that
finger meets it and is stopped by it). Of the centres on a grid round the space the fingers
sweep, the first ball is the one that the most fingers reach (the shallowest going deepest
among equals); further balls serve the fingers left, as a hand whose fingers close in
planes far apart needs. Fingers that no ball reaches are listed (their cables hold them).

    .venv/bin/python benchmarks/bench_sim.py
"""

from __future__ import annotations

import json
import shutil
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from handloom.design_file import load_design
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record
from handloom.sim.export import write_sim
from handloom.sim.from_design import design_sim_model
from handloom.sim.hand import SimHand
from handloom.sim.model import SimModel
from handloom.sim.motion import close_and_open
from timing import median_seconds

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HANDS = ("egg", "wing_screw", "water_bottle", "scissors")
REPEATS = 3
SPEED_REPEATS = 5
SECONDS = 2.0  # simulated, per speed run
CLEARANCE = 0.001  # m: the ball's gap to the hand at rest
DEPTH = 0.004  # m: how far into the ball every finger's free sweep goes
SNAPSHOTS = 24  # samples of the free closing motion
GRID = 28  # candidate centres a side, over the box the fingers sweep
SPACING = 0.0015  # m between surface samples of the collision pieces
MIN_RADIUS = 0.005  # m: a ball smaller than this is a probe, not an object
MAX_RADIUS = 0.05  # m: a ball larger than this is a wall (a bottle is 35 mm)
PAD = 0.02  # m: centres are tried this far round the box the fingers sweep

Points = NDArray[np.float64]


def fingers(model: SimModel) -> dict[str, list[str]]:
    """Each fingertip (a body with no children) and the bodies from it down to the palm."""
    parent = {b.name: b.parent for b in model.bodies}
    tips = [b.name for b in model.bodies if b.parent is not None and b.name not in parent.values()]
    out = {}
    for tip in tips:
        chain, body = [], tip
        while parent[body] is not None:
            chain.append(body)
            body = parent[body]  # type: ignore[assignment]
        out[tip] = chain
    return out


def _surface_samples(compiled: mujoco.MjModel) -> dict[int, Points]:
    """Points spread over each collision piece's surface (a hull's vertices alone leave its
    flat faces empty), in the geom's frame: one per SPACING² of area."""
    out = {}
    for g in range(compiled.ngeom):
        if compiled.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or compiled.geom_contype[g] == 0:
            continue
        mesh = int(compiled.geom_dataid[g])
        start, count = compiled.mesh_vertadr[mesh], compiled.mesh_vertnum[mesh]
        hull = trimesh.convex.convex_hull(compiled.mesh_vert[start : start + count])
        samples = max(64, int(hull.area / SPACING**2))
        points = trimesh.sample.sample_surface(hull, samples, seed=0)[0]
        out[g] = np.concatenate([np.asarray(points), hull.vertices])
    return out


def _hull_points(compiled: mujoco.MjModel, data: mujoco.MjData, samples: dict[int, Points],
                 bodies: set[int]) -> Points:  # fmt: skip
    """The collision pieces' surface points of ``bodies`` in the world, as they are in ``data``."""
    out = [
        data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
        for g, local in samples.items()
        if int(compiled.geom_bodyid[g]) in bodies
    ]
    return np.concatenate(out) if out else np.zeros((0, 3))


@dataclass(frozen=True)
class Ball:
    centre: Points  # m, world
    radius: float  # m
    fingers: tuple[str, ...]  # the fingertips whose chains close on it
    depth: float  # m: the least of those fingers' free sweeps into it


def place_balls(xml: Path, model: SimModel) -> tuple[list[Ball], list[str]]:
    """Fixed balls the fingers close on, each clear of the hand at rest, as few as will take
    DEPTH out of every finger's free sweep, and the fingers none can (a finger its cables
    hold still); a hand with no finger gets none (its number is the bare model's cost)."""
    compiled = mujoco.MjModel.from_xml_path(str(xml))
    hand = SimHand(compiled)
    ids = {b.name: compiled.body(b.name).id for b in model.bodies}
    samples = _surface_samples(compiled)
    everything = set(ids.values())
    rest = _hull_points(compiled, hand.data, samples, everything)
    chains = fingers(model)
    if not chains:
        return [], []  # one rigid part: nothing closes (and MuJoCo checks no fixed-fixed pair)
    stages = close_and_open(hand)
    hand.set_motor_goals(stages[1].goals)
    sweeps: dict[str, list[Points]] = {tip: [] for tip in chains}
    for _ in range(SNAPSHOTS):
        hand.step(stages[1].seconds / SNAPSHOTS)
        for tip, chain in chains.items():
            sweeps[tip].append(_hull_points(compiled, hand.data, samples, {ids[b] for b in chain}))
    swept = {tip: np.concatenate(s) for tip, s in sweeps.items()}
    everywhere = np.concatenate(list(swept.values()))
    low, high = everywhere.min(axis=0) - PAD, everywhere.max(axis=0) + PAD
    axes = [np.linspace(a, b, GRID) for a, b in zip(low, high, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    # a ball's radius at a centre is its room at rest; a finger's depth into it is that room
    # less the finger's nearest approach while closing freely
    radius = np.minimum(cKDTree(rest).query(grid)[0] - CLEARANCE, MAX_RADIUS)
    radius[radius < MIN_RADIUS] = -np.inf
    depths = {tip: radius - cKDTree(points).query(grid)[0] for tip, points in swept.items()}
    balls, left = [], set(chains)
    while left:
        reached = np.array([depths[t] >= DEPTH for t in sorted(left)])
        count = reached.sum(axis=0)
        if count.max() == 0:
            break
        shallowest = np.min([depths[t] for t in sorted(left)], axis=0, initial=np.inf,
                            where=reached)  # fmt: skip
        score = np.where(count == count.max(), shallowest, -np.inf)
        best = int(np.argmax(score))
        on = tuple(t for t, r in zip(sorted(left), reached[:, best], strict=True) if r)
        balls.append(Ball(grid[best], float(radius[best]), on, float(score[best])))
        left -= set(on)
    return balls, sorted(left)


def with_balls(xml: Path, model: SimModel, balls: list[Ball], boxes: bool) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(xml))
    if boxes:
        for geom in list(spec.geoms):
            if geom.classname.name == "collision":
                spec.delete(geom)
        for body in model.bodies:
            low, high = body.mesh.bounds
            spec.body(body.name).add_geom(
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=((high - low) / 2).tolist(),
                pos=((high + low) / 2).tolist(),
            )
        # as in our export: bodies whose boxes touch at rest do not collide (the joints'
        # ranges stop them), so both models have the same contacts, those with the balls
        rest = mujoco.MjData(compiled := spec.compile())
        mujoco.mj_forward(compiled, rest)
        pairs = {
            tuple(sorted(compiled.body(compiled.geom_bodyid[g]).name for g in (c.geom1, c.geom2)))
            for c in rest.contact[: rest.ncon]
        }
        for a, b in sorted(pairs):
            spec.add_exclude(bodyname1=a, bodyname2=b)
    for k, ball in enumerate(balls):
        spec.worldbody.add_geom(name=f"ball{k}", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                size=[ball.radius, 0, 0], pos=ball.centre.tolist())  # fmt: skip
    return spec.compile()


def _contacts_per_finger(compiled: mujoco.MjModel, data: mujoco.MjData, model: SimModel
                         ) -> dict[str, int]:  # fmt: skip
    balls = {g for g in range(compiled.ngeom) if compiled.geom(g).name.startswith("ball")}
    owner: dict[int, list[str]] = {}
    for tip, chain in fingers(model).items():
        for body in chain:
            owner.setdefault(compiled.body(body).id, []).append(tip)
    counts = dict.fromkeys(fingers(model), 0)
    counts["palm"] = 0
    for contact in data.contact[: data.ncon]:
        if not {contact.geom1, contact.geom2} & balls:
            continue
        other = contact.geom2 if contact.geom1 in balls else contact.geom1
        for tip in owner.get(int(compiled.geom_bodyid[other]), ["palm"]):
            counts[tip] += 1
    return counts


def closing_speed(compiled: mujoco.MjModel, model: SimModel) -> tuple[float, dict[str, int]]:
    """Steps per second of every motor closing on the ball, and each finger's contacts on it
    at the end (a contact on a body two fingers share counts for both)."""
    hand = SimHand(compiled)
    hand.set_motor_goals(close_and_open(hand)[1].goals)
    steps = round(SECONDS / float(compiled.opt.timestep))
    start = time.perf_counter()
    hand.step(SECONDS)
    rate = steps / (time.perf_counter() - start)
    return rate, _contacts_per_finger(compiled, hand.data, model)


def _measure(name: str) -> dict[str, object]:
    design, record = load_design(EXAMPLES / f"{name}.json")
    shape = shape_from_record(assemble(design), record.shape, name) if record.shape else None
    cache = Path(tempfile.mkdtemp(prefix="bench-sim-cache-"))
    out = Path(tempfile.mkdtemp(prefix="bench-sim-"))

    def cold() -> None:
        shutil.rmtree(cache, ignore_errors=True)
        write_sim(design_sim_model(design, shape, record.sensors, cache=cache), out / "sim")

    def warm() -> None:
        write_sim(design_sim_model(design, shape, record.sensors, cache=cache), out / "sim")

    cold_s = median_seconds(cold, REPEATS)
    warm_s = median_seconds(warm, REPEATS)
    model = design_sim_model(design, shape, record.sensors, cache=cache)
    xml = write_sim(model, out / "sim")
    balls, unreached = place_balls(xml, model)
    ours_model = with_balls(xml, model, balls, boxes=False)
    boxes_model = with_balls(xml, model, balls, boxes=True)
    # interleaved, so that a busy machine slows both alike; the median of each
    runs = [(closing_speed(ours_model, model), closing_speed(boxes_model, model))
            for _ in range(SPEED_REPEATS)]  # fmt: skip
    ours = statistics.median(r[0][0] for r in runs)
    boxes = statistics.median(r[1][0] for r in runs)
    ours_contacts, boxes_contacts = runs[0][0][1], runs[0][1][1]
    timestep = float(ours_model.opt.timestep)
    shutil.rmtree(out, ignore_errors=True)
    shutil.rmtree(cache, ignore_errors=True)
    return {
        "hand": name,
        "bodies": len(model.bodies),
        "convex_pieces": sum(len(b.hulls) for b in model.bodies),
        "export_s_cold_cache": round(cold_s, 2),
        "export_s_warm_cache": round(warm_s, 2),
        "balls": [
            {
                "centre_mm": [round(v * 1000, 1) for v in b.centre],
                "radius_mm": round(b.radius * 1000, 1),
                "fingers": list(b.fingers),
                "least_sweep_into_it_mm": round(b.depth * 1000, 1),
            }
            for b in balls
        ],
        "fingers_no_ball_reaches": unreached,
        "steps_per_s": round(ours),
        "steps_per_s_one_box_per_body": round(boxes),
        "speed_vs_boxes": round(ours / boxes, 2),
        "real_time_factor": round(ours * timestep, 2),
        "real_time_factor_boxes": round(boxes * timestep, 2),
        "contacts_on_the_ball_per_finger": ours_contacts,
        "contacts_on_the_ball_per_finger_boxes": boxes_contacts,
    }


if __name__ == "__main__":
    print(json.dumps([_measure(name) for name in HANDS], indent=2))
