"""Benchmark the simulation stage; prints JSON.

For each paper hand (its shipped file): the export's time with an empty collision cache and
with a warm one (median of repeats), and MuJoCo steps per second while every motor closes its
joint on a fixed ball held over the fingers' last pins, for our model (convex pieces per cage
cell) and for the same tree with one box per body (the issue asks ours to be at least half that
speed), with how many contacts hold the ball at the end.

    .venv/bin/python benchmarks/bench_sim.py
"""

from __future__ import annotations

import json
import shutil
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from handloom.design_file import load_design
from handloom.parts.assembly import assemble
from handloom.shape.record import shape_from_record
from handloom.sim.export import write_sim
from handloom.sim.from_design import design_sim_model
from handloom.sim.hand import SimHand
from handloom.sim.model import SimModel
from timing import median_seconds

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HANDS = ("egg", "wing_screw", "water_bottle", "scissors")
REPEATS = 3
SECONDS = 2.0  # simulated, per speed run
BALL = 0.02  # m radius


def _with_ball(xml: Path, model: SimModel, boxes: bool) -> mujoco.MjModel:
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
    # Over the last pins of the fingers, on the palmar side: a finger flexing stands up into it.
    parents = {b.parent for b in model.bodies}
    tips = [b.origin for b in model.bodies if b.name not in parents] or [
        b.com for b in model.bodies
    ]
    centre = np.mean(tips, axis=0)
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[BALL, 0, 0],
                            pos=(centre + np.array([0, 0, BALL + 0.012])).tolist())  # fmt: skip
    return spec.compile()


def _steps_per_second(compiled: mujoco.MjModel) -> tuple[float, int]:
    """Steps per second of closing every joint, and how many contacts hold the ball at the end
    (the world's own geom: body 0)."""
    hand = SimHand(compiled)
    hand.set_motor_goals({m: 2.0 for m in hand.motors})  # close everything
    steps = round(SECONDS / float(compiled.opt.timestep))
    start = time.perf_counter()
    hand.step(SECONDS)
    rate = steps / (time.perf_counter() - start)
    data = hand.data
    on_ball = sum(
        1
        for c in data.contact[: data.ncon]
        if 0 in (compiled.geom_bodyid[c.geom1], compiled.geom_bodyid[c.geom2])
    )
    return rate, on_ball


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
    ours, touching = _steps_per_second(_with_ball(xml, model, boxes=False))
    boxes, touching_boxes = _steps_per_second(_with_ball(xml, model, boxes=True))
    shutil.rmtree(out, ignore_errors=True)
    shutil.rmtree(cache, ignore_errors=True)
    return {
        "hand": name,
        "bodies": len(model.bodies),
        "convex_pieces": sum(len(b.hulls) for b in model.bodies),
        "export_s_cold_cache": round(cold_s, 2),
        "export_s_warm_cache": round(warm_s, 2),
        "steps_per_s": round(ours),
        "steps_per_s_one_box_per_body": round(boxes),
        "speed_vs_boxes": round(ours / boxes, 2),
        "contacts_on_the_ball": touching,
        "contacts_on_the_ball_boxes": touching_boxes,
    }


if __name__ == "__main__":
    print(json.dumps([_measure(name) for name in HANDS], indent=2))
