"""The simulation in a build: ``sim/`` (the model), the hand drawn in simulation at rest and with
every motor closed (``sim/hand.png``, ``sim/closed.png``), and the assembly sheet's section that
tells the builder what each motor does (the cable it winds in, the turn that closes its joint).

It runs once the fabrication package is written, as the build's last stage, and rewrites the
sheet with its section; the sheet's own pictures are not drawn again.
"""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path

from handloom.design_file import SensorsRecord
from handloom.files import write_bytes_atomic
from handloom.make.assembly_sheet import rewrite_assembly_sheet
from handloom.make.package import BuildResult, Progress, SimulatedMotor, SimulationSection
from handloom.shape.control_points import Shape
from handloom.sim.export import write_sim
from handloom.sim.from_design import build_sim_model
from handloom.sim.hand import SimHand
from handloom.sim.model import SimModel, summary
from handloom.sim.motion import close_and_open, closing_end, pulling_cable
from handloom.sim.readout import NoiseModel
from handloom.sim.render import camera, draw, offscreen, png_bytes

SIM = "sim"
REST_PICTURE = "hand.png"
CLOSED_PICTURE = "closed.png"


def simulation_section(xml: Path, model: SimModel, pictures: bool) -> SimulationSection:
    """Close every motor together in simulation (the video's first move), and say where each
    joint got; with ``pictures``, draw the hand at rest and closed beside ``xml``."""
    hand = SimHand.load(xml, NoiseModel(enabled=False))
    targets = {j: closing_end(hand, j) for j in hand.motors}
    stages = close_and_open(hand)
    turns = stages[1].goals  # every joint to its closing end together
    cables = {j: hand.tendons[pulling_cable(hand, j)].removeprefix(f"{j}-") for j in hand.motors}
    shown: list[tuple[str, str]] = []
    with offscreen(hand.model) if pictures else nullcontext() as renderer:
        view = camera(hand.model, hand.data, 1.1)
        if renderer is not None:
            write_bytes_atomic(
                xml.parent / REST_PICTURE, png_bytes(draw(renderer, hand.data, view))
            )
            shown.append((f"{SIM}/{REST_PICTURE}", "the hand in simulation, at rest"))
        if hand.motors:
            hand.set_motor_goals(turns)
            hand.step(stages[1].seconds)
            if renderer is not None:
                image = draw(renderer, hand.data, view)
                write_bytes_atomic(xml.parent / CLOSED_PICTURE, png_bytes(image))
                shown.append((f"{SIM}/{CLOSED_PICTURE}", "every motor closing its joint"))
    reached = hand.joint_angles()
    motors = tuple(
        SimulatedMotor(j, cables[j], turns[j], targets[j], reached[j])
        for j in sorted(hand.motors, key=_node_order)
    )
    return SimulationSection(summary(model), tuple(shown), motors)


def _node_order(node: str) -> tuple[str, int]:
    """k3 before k5, j7 before j10."""
    letters = node.rstrip("0123456789")
    return letters, int(node[len(letters) :] or 0)


def write_build_sim(
    result: BuildResult,
    shape: Shape | None,
    sensors: SensorsRecord | None,
    *,
    title: str,
    pictures: bool,
    cache: Path | None = None,
    progress: Progress | None = None,
) -> SimModel:
    """Write ``sim/`` into the build's folder, draw it (with ``pictures``) and add the
    simulation's section to its assembly sheet."""
    tell = progress or (lambda what, done, total: None)
    tell("simulation model", 0, 2)
    model = build_sim_model(result, shape, sensors, title, cache)
    xml = write_sim(model, result.directory / SIM)
    tell("simulation model", 1, 2)
    section = simulation_section(xml, model, pictures)
    rewrite_assembly_sheet(result, title=title, pictures=pictures, simulation=section)
    tell("simulation model", 2, 2)
    return model
