"""The design-graph picture: well-formed SVG, a node each, the paper's colours, the grid layout."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from conftest import s
from handloom.grammar.derivation import derive
from handloom.grammar.graph_svg import NON_TERMINAL, TERMINAL, render_svg
from handloom.paper.hands import PAPER_HANDS

SVG = "{http://www.w3.org/2000/svg}"


def _nodes(svg: str) -> dict[str, tuple[float, float, str]]:
    root = ET.fromstring(svg)
    found = {}
    for group in root.iter(f"{SVG}g"):
        circle = group.find(f"{SVG}circle")
        assert circle is not None
        found[group.attrib["data-node"]] = (
            float(circle.attrib["cx"]),
            float(circle.attrib["cy"]),
            circle.attrib["fill"],
        )
    return found


@pytest.mark.parametrize("name", list(PAPER_HANDS))
def test_every_node_is_drawn_once_in_its_colour(name):
    design = PAPER_HANDS[name].design()
    nodes = _nodes(render_svg(design, name))
    assert set(nodes) == {n.name for n in design.nodes.values()}
    assert {fill for _, _, fill in nodes.values()} == {TERMINAL}
    positions = [(x, y) for x, y, _ in nodes.values()]
    assert len(set(positions)) == len(positions)  # no two nodes on top of each other


def test_a_very_long_finger_is_drawn(grammar):
    steps = [s("Rp2", "W0", side="up"), s("Rf3", "k1"), s("Rf5", "B2")]
    steps += [s("Rf14", f"S{i}") for i in range(2, 1202)] + [s("Rf15", "S1202")]
    nodes = _nodes(render_svg(derive(grammar, steps)))
    assert len(nodes) == 1203


def test_non_terminals_are_green_and_the_palm_sits_on_its_grid(grammar):
    design = derive(grammar, [s("Rp1", "W0", side="up"), s("Rp5", "C1", side="left")])
    nodes = _nodes(render_svg(design))
    assert {name: fill for name, (_, _, fill) in nodes.items()} == {
        "W0": NON_TERMINAL, "C1": NON_TERMINAL, "C2": NON_TERMINAL,
    }  # fmt: skip
    w, c1, c2 = nodes["W0"], nodes["C1"], nodes["C2"]
    assert c1[0] == w[0] and c1[1] < w[1]  # up on the grid is up in the picture
    assert c2[1] == c1[1] and c2[0] < c1[0]  # left is left
