"""Cable routing: two cables per driven joint, from the wrist's mounting face to the joint.

In the hollow palm a cable runs from bushing hole to bushing hole. From the knuckle on, each
cable has a lane of its own across the finger's section, kept through every part up to its joint,
where it is anchored on the side it pulls: the palmar side flexes, the dorsal side extends. Lanes
are given to cables by a small search so that no two cables share one, each pulls on its own
side, and in a fork no two channels at one height cross on their way to different branches.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from handloom.errors import HandloomError
from handloom.grammar.design import ROOT
from handloom.parts.assembly import Assembly, Placed
from handloom.parts.component_model import Channel, Lane
from handloom.parts.dimensions import DIMENSIONS
from handloom.parts.frames import apply

LANES: tuple[Lane, ...] = tuple(
    (x, z)
    for x, z in product(sorted({s * o for o in DIMENSIONS.lane_offsets for s in (-1, 1)}), repeat=2)
)
KNUCKLE_LANES: dict[str, Lane] = {
    "positive": (DIMENSIONS.lane_offsets[1], 0.0),
    "negative": (-DIMENSIONS.lane_offsets[1], 0.0),
}
LANE_TOLERANCE = 1e-6


class CableRoutingError(HandloomError):
    """The cables of a finger do not fit its section."""


@dataclass(frozen=True)
class Cable:
    """One cable of a driven joint: ``side`` is ``flexor``/``extensor`` for a pin joint and
    ``positive``/``negative`` (the sense it turns the knuckle) for an adduction knuckle."""

    joint: str
    side: str
    path: NDArray[np.float64]  # (n, 3) waypoints from the wrist's mounting face to the anchor
    nodes: tuple[str, ...]

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())


@dataclass(frozen=True)
class Routing:
    cables: tuple[Cable, ...]
    channels: dict[int, tuple[Channel, ...]]  # node id → channels to cut, in its own frame
    bushings: int  # palm wall holes that cables pass (each holds one bushing)


def _path_to(assembly: Assembly, node_id: int) -> list[Placed]:
    chain = []
    current: int | None = node_id
    while current is not None:
        chain.append(assembly.placed[current])
        current = assembly.placed[current].node.parent
    return chain[::-1]


def _exits(chain: list[Placed]) -> list[str | None]:
    return [nxt.node.parent_port for nxt in chain[1:]] + [None]


def _entries(chain: list[Placed]) -> list[str]:
    return ["down" if p.node.id == ROOT else (p.entry or "") for p in chain]


@dataclass(frozen=True)
class _Candidate:
    """A lane a cable could take, followed through the parts it crosses."""

    lane: Lane  # in the knuckle's frame
    lanes: tuple[Lane, ...]  # in each part's own frame, from the knuckle on
    forks: tuple[tuple[int, float, float, int], ...]  # (fork node, height, across, branch rank)


def _propagate(chain: list[Placed], start: int, lane: Lane) -> _Candidate:
    """The lane in each part's own frame from ``chain[start]`` on, and where it crosses forks."""
    lanes = [lane]
    forks = []
    exits = _exits(chain)
    entries = _entries(chain)
    for i in range(start, len(chain) - 1):
        p, nxt = chain[i], chain[i + 1]
        rank = p.model.branch_order.get(exits[i] or "")
        if rank is not None:
            x, z = lanes[-1]
            forks.append((p.node.id, round(z, 6), x, rank))
        end = p.model.route(entries[i], exits[i], lanes[-1]).points[-1]
        to_next = np.asarray(np.linalg.inv(nxt.placement), dtype=np.float64)
        local = apply(to_next, apply(p.placement, np.array([end])))[0]
        lanes.append((float(local[0]), float(local[2])))
    return _Candidate(lane, tuple(lanes), tuple(forks))


def _compatible(a: _Candidate, b: _Candidate) -> bool:
    """Two cables' lanes can coexist: different lanes, and in every fork both cross at one
    height, the one going to the branch further left stays left (so the channels never cross)."""
    if a.lane == b.lane:
        return False
    for node_a, z_a, x_a, rank_a in a.forks:
        for node_b, z_b, x_b, rank_b in b.forks:
            if (
                node_a == node_b
                and z_a == z_b
                and rank_a != rank_b
                and (x_a < x_b) != (rank_a < rank_b)
            ):
                return False
    return True


SEARCH_BUDGET = 200_000  # candidate tries before the search gives up


def _assign(options: list[list[_Candidate]]) -> list[_Candidate] | None:
    """One candidate per cable, pairwise compatible, or None if there is none.

    First a bipartite matching, which ignores the forks: if even that fails, no assignment
    exists. Then a backtracking search, most constrained cable first, within a budget.
    """
    graph = nx.Graph()
    cables = [("cable", c) for c in range(len(options))]
    graph.add_nodes_from(cables)
    for c, candidates in enumerate(options):
        graph.add_edges_from((("cable", c), ("lane", k.lane)) for k in candidates)
    matching = nx.bipartite.hopcroft_karp_matching(graph, top_nodes=cables)
    if any(cable not in matching for cable in cables):
        return None
    order = sorted(range(len(options)), key=lambda c: len(options[c]))
    chosen: dict[int, _Candidate] = {}
    tries = 0

    def search(k: int) -> bool:
        nonlocal tries
        if k == len(order):
            return True
        cable = order[k]
        for candidate in options[cable]:
            tries += 1
            if tries > SEARCH_BUDGET:
                return False
            if all(_compatible(candidate, other) for other in chosen.values()):
                chosen[cable] = candidate
                if search(k + 1):
                    return True
                del chosen[cable]
        return False

    return [chosen[c] for c in range(len(options))] if search(0) else None


def _first_lane_part(chain: list[Placed]) -> int:
    """Index of the knuckle (the first part whose route uses a lane)."""
    for i, p in enumerate(chain):
        if not p.model.hollow:
            return i
    raise CableRoutingError(
        f"{chain[-1].name} has no part with cable lanes on its way to the wrist"
    )


def route_cables(assembly: Assembly) -> Routing:
    """Route the two cables of every driven joint and the channels each part needs."""
    driven = [j for j in assembly.joints if j.driven]
    by_name = {p.name: p for p in assembly.placed.values()}
    requests: dict[int, list[tuple[str, str, list[Placed]]]] = {}  # knuckle node → cables
    fixed: list[tuple[str, str, list[Placed], Lane]] = []
    for joint in driven:
        chain = _path_to(assembly, by_name[joint.node].node.id)
        first = _first_lane_part(chain)
        if first == len(chain) - 1:  # the knuckle's own cables
            for side, lane in KNUCKLE_LANES.items():
                fixed.append((joint.node, side, chain, lane))
            continue
        for side in ("flexor", "extensor"):
            requests.setdefault(chain[first].node.id, []).append((joint.node, side, chain))

    assigned: list[tuple[str, str, list[Placed], Lane]] = list(fixed)
    for knuckle_id, cables in requests.items():
        options = []
        for _, side, chain in cables:
            first = _first_lane_part(chain)
            sign = 1 if side == "flexor" else -1
            candidates = [_propagate(chain, first, lane) for lane in LANES]
            options.append([c for c in candidates if c.lanes[-1][1] * sign > 0])
        found = _assign(options)
        if found is None:
            raise CableRoutingError(
                f"the cables of the finger on {assembly.placed[knuckle_id].name} "
                f"({len(cables)} of them, {len(cables) // 2} driven joints) do not fit its "
                f"{len(LANES)} lanes, each on its pulling side, none crossing at a fork. "
                "Lock some joints, or use "
                "fewer joints per finger."
            )
        for (joint_name, side, chain), candidate in zip(cables, found, strict=True):
            assigned.append((joint_name, side, chain, candidate.lane))

    channels: dict[int, list[Channel]] = {}
    cables_out: list[Cable] = []
    holes: set[tuple[float, float, float]] = set()
    for joint_name, side, chain, lane in assigned:
        first = _first_lane_part(chain)
        lanes = _propagate(chain, first, lane).lanes if first < len(chain) - 1 else (lane,)
        entries, exits = _entries(chain), _exits(chain)
        points: list[NDArray[np.float64]] = []
        for i, p in enumerate(chain):
            lane_here = lanes[i - first] if i >= first else None
            route = p.model.route(entries[i], exits[i], lane_here)
            world = apply(p.placement, np.array(route.points))
            points.extend(world)
            channels.setdefault(p.node.id, []).extend(route.channels)
            if p.model.hollow:
                for point in world[[0, -1]]:
                    holes.add(tuple(np.round(point, 3)))
        path = _dedupe(np.array(points))
        cables_out.append(Cable(joint_name, side, path, tuple(p.name for p in chain)))
    cables_out.sort(key=lambda c: (c.joint, c.side))
    return Routing(
        cables=tuple(cables_out),
        channels={k: tuple(dict.fromkeys(v)) for k, v in channels.items()},
        bushings=len(holes) - len({tuple(np.round(c.path[0], 3)) for c in cables_out}),
    )


def _dedupe(points: NDArray[np.float64]) -> NDArray[np.float64]:
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9
    return points[keep]
