"""The numbered example scripts run as their docstrings say, and print what they promise."""

from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT

SCRIPTS = ROOT / "examples" / "scripts"


def run_script(name: str, *args: str, cwd) -> str:
    result = subprocess.run(
        [sys.executable, str(SCRIPTS / name), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_every_script_is_tested():
    assert sorted(p.name for p in SCRIPTS.glob("*.py")) == [
        "01_build_a_hand.py",
        "02_random_hands.py",
        "03_design_space.py",
        "04_printable_parts.py",
        "05_scissors_pressure.py",
    ]


def test_build_a_hand(tmp_path):
    out = run_script("01_build_a_hand.py", "hand.json", cwd=tmp_path)
    assert "refused: Rf7 at B3 turn 45: turn 45 is not one of 0, 90, 180, 270" in out
    assert "after:  w(up:c(up:k(finger:j(distal:l(distal:t)))));p complete" in out
    assert json.loads((tmp_path / "hand.json").read_text())["derivation"][0]["rule"] == "Rp1"


def test_random_hands(tmp_path):
    out = run_script("02_random_hands.py", "8", cwd=tmp_path)
    assert out.startswith("8 random hands, ")


def test_design_space(tmp_path):
    out = run_script("03_design_space.py", cwd=tmp_path)
    assert "fingers of at most 3 segments: 3,668" in out
    assert "3 x 3 palm: 59,792 palms, 1.57e+23 hands" in out


def test_printable_parts(tmp_path):
    out = run_script("04_printable_parts.py", "parts", cwd=tmp_path)
    assert "21 components" in out and "joint j16: pin ab/adduction, palm → segment-j16" in out
    assert "palm:" in out and "problems: 0" in out
    # the hand's 7 parts and its motor box: two halves, a strap and a spool per servo
    assert len(list((tmp_path / "parts" / "parts").glob("*.stl"))) == 7 + 2 + 2 * 6


def test_scissors_pressure(tmp_path):
    out = run_script("05_scissors_pressure.py", str(ROOT / "examples" / "scissors.json"), "1",
                     cwd=tmp_path)  # fmt: skip
    rows = {line[:28].strip(): line[28:].split() for line in out.splitlines()[2:] if line}
    # a real trial: the thumb reads more pressing the acrylic than cutting the paper
    assert float(rows["acrylic: pressing"][3]) > 2 * float(rows["paper: cutting"][3])
