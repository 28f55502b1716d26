"""The handloom command line, driven as a user would, checking files on disk."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cli_helpers import run
from conftest import ROOT
from handloom.design_file import load_design


@pytest.mark.parametrize("name", ["egg", "wing_screw", "water_bottle", "scissors"])
def test_example_writes_the_shipped_file(tmp_path, name):
    path = tmp_path / f"{name}.json"
    run("example", name, "-o", path)
    assert path.read_bytes() == (ROOT / "examples" / f"{name}.json").read_bytes()


def test_example_without_a_name_lists_them_and_a_wrong_name_fails():
    listing = run("example")
    assert all(name in listing for name in ("egg", "wing_screw", "water_bottle", "scissors"))
    assert "no example 'hand'" in run("example", "hand", code=1)


def test_example_to_standard_output():
    output = run("example", "wing_screw", "-o", "-")
    assert output == (ROOT / "examples" / "wing_screw.json").read_text()


def test_new_refuses_to_overwrite(tmp_path):
    path = tmp_path / "d.json"
    run("new", path)
    assert "exists; pass --force" in run("new", path, code=1)
    run("new", path, "--force")


def test_build_a_hand_with_apply_and_undo(tmp_path):
    path = tmp_path / "hand.json"
    run("new", path)
    assert "Rp1" in run("rules", path)
    assert "added C1" in run("apply", path, "Rp1", "--at", "W0", "--side", "up")
    assert "added k2" in run("apply", path, "Rp4", "--at", "C1", "--side", "up")
    assert "relabelled C1→c1" in run("apply", path, "Rp7", "--at", "C1")
    assert "relabelled W0→w0" in run("apply", path, "Rf3", "--at", "k2")
    run("apply", path, "Rf4", "--at", "B3")
    assert "undid Rf4 at B3" in run("undo", path)
    run("apply", path, "Rf7", "--at", "B3", "--turn", "90")
    run("apply", path, "Rf4", "--at", "B5")
    out = run("apply", path, "Rf2")  # the only target, so --at may be left out
    assert "the design is complete" in out
    design, _ = load_design(path)
    assert design.complete
    assert design.key() == "w(up:c(up:k(finger@90:j(distal:l(distal:t)))));p"
    assert "complete: no rule applies" in run("rules", path)


def test_a_rule_that_does_not_apply_fails_and_leaves_the_file_alone(tmp_path):
    path = tmp_path / "egg.json"
    run("example", "egg", "-o", path)
    run("undo", path, "--steps", "20")
    before = path.read_bytes()
    out = run("apply", path, "Rp4", "--at", "C1", "--side", "down", code=1)
    assert "Rp4 at C1 side down: C1's down side is where it joins its parent W0" in out
    assert "what applies at C1" in out
    assert path.read_bytes() == before
    out = run("apply", path, "Rp4", "--at", "C1", "--side", "north", code=2)
    assert path.read_bytes() == before


def test_apply_json_reports_the_change(tmp_path):
    path = tmp_path / "hand.json"
    run("new", path)
    run("apply", path, "Rp2", "--at", "W0", "--side", "up")
    change = json.loads(run("apply", path, "Rf3", "--at", "1", "--json"))
    assert change["step"] == {"rule": "Rf3", "at": "k1"}
    assert change["added"] == ["B2"]
    assert change["relabelled"] == [{"node": "w0", "from": "W", "to": "w"}]
    assert change["complete"] is False and change["key"] == "w(up:k(finger:B))"


def test_apply_without_at_lists_the_targets(tmp_path):
    path = tmp_path / "egg.json"
    run("example", "egg", "-o", path)
    run("undo", path, "--steps", "19")
    out = run("apply", path, "Rf3", code=1)
    assert "Rf3: say where with --at: it applies at k3, k5" in out


def test_undo_drops_a_lock_whose_joint_it_takes_back(tmp_path):
    path = tmp_path / "hand.json"
    run("new", path)
    run("apply", path, "Rp2", "--at", "W0", "--side", "up")
    run("apply", path, "Rf3", "--at", "k1")
    run("apply", path, "Rf7", "--at", "B2")
    run("lock", path, "j2")
    run("lock", path, "k1")
    run("undo", path)
    design, _ = load_design(path)
    assert [design.nodes[i].name for i in design.locked] == ["k1"]


def test_a_user_grammar_is_found_from_the_design_files_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    grammar = (ROOT / "src" / "handloom" / "grammar" / "reference_grammar.toml").read_text()
    Path("mine.toml").write_text(grammar)
    Path("designs").mkdir()
    run("new", "designs/hand.json", "--grammar", "mine.toml")
    assert json.loads(Path("designs/hand.json").read_text())["grammar"] == "../mine.toml"
    assert "Rp1" in run("rules", "designs/hand.json")


def test_apply_an_unknown_rule(tmp_path):
    path = tmp_path / "hand.json"
    run("new", path)
    assert "Rp9: no such rule; the grammar has Rp1" in run("apply", path, "Rp9", code=1)


def test_a_broken_design_file_is_reported_not_crashed_on(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"schema_version": 1, "derivation": [{"rule": "Rp1", "at": "W0"}]}')
    out = run("show", path, code=1)
    assert "$.derivation[0]: Rp1 at W0: choose a side: up, down, left, right" in out


def test_show_json_has_the_documented_fields(tmp_path):
    path = tmp_path / "egg.json"
    run("example", "egg", "-o", path)
    summary = json.loads(run("show", path, "--json"))
    assert summary["complete"] is True
    assert summary["counts"] == {"w": 1, "c": 3, "k": 2, "f": 2, "j": 4, "a": 4, "t": 4}
    assert summary["fingers"] == 4
    assert summary["key"].startswith("w(up:c(left:c(up:k(finger:f2(")
    types = [j["type"] for j in summary["joints"]]
    # the inner two fingers (j10, j14) turned to sweep in the palm's plane, to pinch the egg
    assert types == ["knuckle adduction"] * 2 + ["pin flexion"] + ["pin ab/adduction"] * 2 + [
        "pin flexion"
    ]


def test_show_text_and_lock(tmp_path):
    path = tmp_path / "bottle.json"
    run("example", "water_bottle", "-o", path)
    run("lock", path, "k5")
    text = run("show", path)
    assert "k5     knuckle adduction  locked" in text and "palm (distal side up)" in text
    run("lock", path, "k5", "--unlock")
    assert json.loads(run("show", path, "--json"))["joints"][0]["driven"] is True
    assert "c1 is not a joint" in run("lock", path, "c1", code=1)


def test_graph_writes_an_svg(tmp_path):
    path = tmp_path / "scissors.json"
    run("example", "scissors", "-o", path)
    run("graph", path, "-o", tmp_path / "scissors.svg")
    assert (tmp_path / "scissors.svg").read_text().startswith("<svg")


def test_count_prints_huge_counts_in_full():
    result = json.loads(run("count", "--grid", "2", "--segments", "8", "--json"))
    assert len(result["hands"]) == 1734 and len(result["fingers_by_segments"]["8"]) == 867
    text = run("count", "--grid", "2", "--segments", "8")
    assert "   8  1.47e+866" in text


def test_count_json():
    result = json.loads(run("count", "--grid", "2", "--fingers", "2", "--segments", "2", "--json"))
    assert result["fingers"] == "15"
    assert result["palms"] == 74
    assert int(result["hands"]) > 0


def test_messages_with_brackets_are_printed_as_they_are(tmp_path):
    grammar = (ROOT / "src" / "handloom" / "grammar" / "reference_grammar.toml").read_text()
    broken = grammar.replace(
        "[options.branches]\nvalues = [2, 3]", "[options.spare]\nvalues = [2, 3]"
    )
    (tmp_path / "g.toml").write_text(broken)
    out = run("new", tmp_path / "d.json", "--grammar", tmp_path / "g.toml", code=1)
    assert "rules[12] (Rf6).options: 'branches' has no domain under [options]" in out


def test_writing_where_no_folder_is_an_error_not_a_crash(tmp_path):
    path = tmp_path / "egg.json"
    run("example", "egg", "-o", path)
    out = run("graph", path, "-o", tmp_path / "missing" / "egg.svg", code=1)
    assert "cannot write the file: No such file or directory" in out
    out = run("example", "egg", "-o", tmp_path / "missing" / "egg.json", code=1)
    assert "cannot write the design file" in out


def test_random_writes_a_complete_design(tmp_path):
    path = tmp_path / "r.json"
    run("random", "-o", path, "--seed", "7")
    first = path.read_bytes()
    assert load_design(path)[0].complete
    run("random", "-o", path, "--seed", "7")
    assert path.read_bytes() == first
