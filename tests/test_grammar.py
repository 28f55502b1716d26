"""The grammar file: the shipped reference grammar, user extensions, and rejected files."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from conftest import REFERENCE_TOML, s
from handloom.errors import GrammarError
from handloom.grammar.derivation import apply_step, derive
from handloom.grammar.rules import load_grammar, parse_grammar


def test_reference_grammar_has_the_13_components_and_22_rules(grammar):
    assert len(grammar.spec.components) == 13
    assert list(grammar.rules) == [f"Rp{i}" for i in range(1, 8)] + [f"Rf{i}" for i in range(1, 16)]
    assert grammar.spec.start == "W"
    assert grammar.palm.symbol == "P" and grammar.palm.closed == "p"


def test_components_keep_one_model_for_both_cases(grammar):
    for upper, lower in (("W", "w"), ("C", "c"), ("F", "f"), ("S", "s")):
        assert grammar.component_id(upper) == grammar.component_id(lower)


def _edited(old: str, new: str, count: int = 1) -> str:
    text = REFERENCE_TOML.read_text()
    assert text.count(old) >= count, old
    return text.replace(old, new, count)


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        (
            'attach = ["l", "B"]',
            'attach = ["l", "Z"]',
            r"rules\[13\] \(Rf7\)\.attach\[1\]: unknown symbol 'Z'",
        ),
        (
            'id = "Rp4"\ngrammar = "palm"',
            'id = "Rp4"\ngrammar = "palm"\ncolour = "red"',
            r"rules\[3\] \(Rp4\)\.colour: Extra inputs are not permitted",
        ),
        ('id = "Rf12"', 'id = "Rf11"', r"rules\[18\] \(Rf11\)\.id: duplicate rule id"),
        (
            'lhs = "Q"\nbecomes = "a"\nattach = ["t"]\nport = "distal"',
            'lhs = "Q"\nbecomes = "a"\nattach = ["t"]\nport = "proximal"',
            r"\(Rf12\)\.port: 'a' has no port 'proximal'",
        ),
        (
            'options = ["turn", "branches"]',
            'options = ["turn", "speed"]',
            r"rules\[12\] \(Rf6\)\.options\[1\]: Input should be 'side', 'turn' or 'branches'",
        ),
        (
            'lhs = "S"\nbecomes = "s"\nattach = ["S"]',
            'lhs = "s"\nbecomes = "s"\nattach = ["S"]',
            r"\(Rf14\)\.lhs: 's' is a terminal",
        ),
        (
            'description = "end the solid section"\n',
            "",
            r"rules\[21\] \(Rf15\)\.description: Field required",
        ),
        (
            'id = "Rp7"\ngrammar = "palm"\nlhs = "C"\nbecomes = "c"',
            'id = "Rp7"\ngrammar = "palm"\nlhs = "C"\nbecomes = "c"\nport = "up"',
            r"\(Rp7\)\.port: a rule that attaches nothing has no port",
        ),
        (
            "values = [2, 3]",
            "values = [2, 3]\nminimum = 1",
            r"options\.branches\.minimum: Extra inputs",
        ),
        (
            'lhs = "F"\nwhen = "k+"\nattach = ["B"]',
            'lhs = "F"\nwhen = "k+"\nattach = ["C"]',
            r"\(Rf10\)\.attach\[0\]: 'C' is a palm part: it goes first, on a side",
        ),
        (
            'lhs = "W"\nattach = ["C"]',
            'lhs = "W"\nattach = ["B"]',
            r"\(Rp1\)\.attach\[0\]: 'B' is not a palm part to put on a side",
        ),
        (
            'lhs = "C"\nbecomes = "c"',
            'lhs = "C"\nbecomes = "k"',
            r"\(Rp7\)\.becomes: 'k' lacks ports 'C' may already use \(up, down, left, right\)",
        ),
        (
            'lhs = "F"\nwhen = "k0"\nbecomes = "f"',
            'lhs = "F"\nwhen = "k0"\nbecomes = "B"',
            r"\(Rf11\)\.becomes: 'B' lacks ports 'F' may already use \(its branches\)",
        ),
        (
            'lhs = "B"\nbecomes = "t"',
            'lhs = "B"\nbecomes = "c"',
            r"\(Rf4\)\.becomes: 'c' is not a finger part like 'B'",
        ),
        (
            "values = [0, 90, 180, 270]",
            'values = ["flex", "abduct"]',
            r"options\.turn\.values: turns",
        ),
        ("values = [2, 3]", "values = [-1, 2]", r"options\.branches\.values: branch counts"),
        (
            't = { component = "rounded_fingertip" }',
            't = { component = "rounded_fingertip" }\n"Ω" = { component = "rounded_fingertip" }',
            r"symbols\.Ω: a symbol is made of the letters A-Z, a-z",
        ),
        (
            'C = { component = "palm_connector" }',
            'C = { component = "palm_conector" }',
            r"symbols\.C\.component: unknown component 'palm_conector'",
        ),
    ],
)
def test_malformed_grammar_names_the_rule_and_the_field(old, new, expected):
    with pytest.raises(GrammarError) as caught:
        parse_grammar(_edited(old, new), "broken.toml")
    message = str(caught.value)
    assert message.startswith("broken.toml: ")
    assert re.search(expected, message), message


def test_invalid_toml_is_reported_with_the_file():
    with pytest.raises(GrammarError, match=r"^broken\.toml: not valid TOML"):
        parse_grammar("schema = 1\n[[rules]\n", "broken.toml")


def test_a_grammar_file_that_is_not_utf8_is_reported(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(b"name = '\xff'\n")
    with pytest.raises(GrammarError, match=r"latin1\.toml: not UTF-8 text \(byte 8\)"):
        load_grammar(path)


def test_missing_grammar_file_is_reported(tmp_path):
    with pytest.raises(GrammarError, match="cannot read the grammar file"):
        load_grammar(tmp_path / "nope.toml")


def test_a_user_adds_a_rule_and_a_symbol_by_editing_data(tmp_path: Path):
    # A shortcut rule and a new terminal (a hooked fingertip on the rounded-tip model), as data.
    extra = """
[[rules]]
id = "Rf16"
grammar = "finger"
lhs = "B"
becomes = "j"
attach = ["l", "h"]
port = "distal"
options = ["turn"]
description = "a joint, a phalanx and a hooked tip in one go"
"""
    text = _edited(
        't = { component = "rounded_fingertip" }',
        't = { component = "rounded_fingertip" }\nh = { component = "rounded_fingertip" }',
    )
    path = tmp_path / "mine.toml"
    path.write_text(text + extra)
    mine = load_grammar(path)
    design = derive(mine, [s("Rp2", "W0", side="up"), s("Rf3", "k1")])
    design, change = apply_step(design, s("Rf16", "B2", turn=90))
    assert [design.nodes[i].symbol for i in change.added] == ["l", "h"]
    design, _ = apply_step(design, s("Rf2", "P"))
    assert design.complete
    assert design.key() == "w(up:k(finger@90:j(distal:l(distal:h))));p"
