"""Every package whole or not at all: a build (or a simulation export) that fails part-way, or is
stopped, leaves its folder as it was; a rebuild replaces the old package whole; a folder that
holds anything else is never replaced."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from cli_helpers import run, runner
from conftest import ROOT
from handloom import files
from handloom.cli import app
from handloom.errors import HandloomError
from handloom.files import staged_folder
from handloom.sim import in_build

WING = ROOT / "examples" / "wing_screw.json"
FAST = ("--no-pictures", "--no-check-knitting")


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _late_failure(monkeypatch: pytest.MonkeyPatch, error: BaseException) -> None:
    """The build's last stage (the simulation's section of the sheet) raises ``error``."""

    def fail(*args: object, **kwargs: object) -> None:
        raise error

    monkeypatch.setattr(in_build, "simulation_section", fail)


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two-renames"])
def test_staged_folder_swaps_in_on_success_and_leaves_the_target_on_any_failure(
    tmp_path, monkeypatch, exchange
):
    if not exchange:  # as on a system without renameat2's exchange
        monkeypatch.setattr(files, "_exchange", lambda a, b: False)
    target = tmp_path / "package"
    with staged_folder(target) as staging:
        (staging / "a.txt").write_text("first")
    assert _tree(target) == {"a.txt": b"first"}
    assert target.stat().st_mode & 0o777 == 0o777 & ~_umask()  # not mkdtemp's private mode
    for error in (RuntimeError("late"), KeyboardInterrupt()):
        with pytest.raises(type(error)), staged_folder(target) as staging:
            (staging / "b.txt").write_text("half")
            raise error
        assert _tree(target) == {"a.txt": b"first"}
    with staged_folder(target) as staging:
        (staging / "b.txt").write_text("second")
    assert _tree(target) == {"b.txt": b"second"}  # replaced whole: a.txt is gone
    assert [p.name for p in tmp_path.iterdir()] == ["package"]  # no staging folder left


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_a_build_that_fails_late_leaves_no_folder_and_an_old_package_whole(tmp_path, monkeypatch):
    out = tmp_path / "wing"
    _late_failure(monkeypatch, HandloomError("the simulation broke"))
    assert "the simulation broke" in run("build", WING, "-o", out, *FAST, code=1)
    assert list(tmp_path.iterdir()) == []  # no folder, no staging folder
    monkeypatch.undo()

    run("build", WING, "-o", out, *FAST)
    (out / "parts" / "stale.stl").write_bytes(b"from an older build")
    before = _tree(out)
    assert {"report.json", "sensor_map.json", "sim/hand.xml"} <= set(before)
    for error in (HandloomError("the simulation broke"), KeyboardInterrupt()):
        _late_failure(monkeypatch, error)
        runner.invoke(app, [str(a) for a in ("build", WING, "-o", out, *FAST)])
        monkeypatch.undo()
        assert _tree(out) == before, type(error)
    assert [p.name for p in tmp_path.iterdir()] == ["wing"]

    run("build", WING, "-o", out, *FAST)  # a rebuild replaces the package whole
    after = _tree(out)
    assert "parts/stale.stl" not in after and set(after) == set(before) - {"parts/stale.stl"}
    assert json.loads(after["report.json"])["problems"] == []


def test_a_folder_that_is_not_a_package_is_refused_before_anything_is_built(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    output = run("build", WING, "-o", mine, *FAST, code=1)
    assert "is not a package (no report.json)" in output
    assert _tree(mine) == {"notes.txt": b"keep me"}
    output = run("sim", "export", WING, "-o", mine, code=1)
    assert "is not a simulation export (no hand.xml)" in output
    assert _tree(mine) == {"notes.txt": b"keep me"}
    design = mine / "hand.json"
    design.write_bytes(WING.read_bytes())
    (mine / "report.json").write_text("{}")  # even a package's folder, if the design is in it
    assert "holds the design file" in run("build", design, "-o", mine, *FAST, code=1)
    assert set(_tree(mine)) == {"notes.txt", "hand.json", "report.json"}


def test_sim_export_that_fails_leaves_the_old_folder(tmp_path, monkeypatch):
    from handloom.sim import export

    out = tmp_path / "sim"
    run("sim", "export", WING, "-o", out)
    before = _tree(out)
    monkeypatch.setattr(export, "urdf", lambda model: (_ for _ in ()).throw(KeyboardInterrupt()))
    stopped = runner.invoke(app, ["sim", "export", str(WING), "-o", str(out)])
    assert stopped.exit_code != 0  # Ctrl-C: click says "Aborted!"
    assert _tree(out) == before
    assert [p.name for p in tmp_path.iterdir()] == ["sim"]


def test_the_working_folder_is_never_replaced(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for target in (".", str(tmp_path.parent)):
        assert "is the working folder or holds it" in run(
            "build", WING, "-o", target, *FAST, code=1
        )
    assert list(tmp_path.iterdir()) == []


def test_a_build_whose_checks_fail_is_still_written_whole_and_exits_1(tmp_path, monkeypatch):
    from handloom.make import build as make_build

    problem = "the servo of j99 runs into palm on its track (1 mm³)"  # as a box check says
    monkeypatch.setattr(make_build, "box_problems", lambda box, solids: [problem])
    out = tmp_path / "wing"
    printed = run("build", WING, "-o", out, *FAST, code=1)
    assert f"check failed: {problem}" in " ".join(printed.split())
    assert json.loads((out / "report.json").read_text())["problems"] == [problem]
    assert (out / "sim" / "hand.xml").is_file() and (out / "sensor_map.json").is_file()
    assert [p.name for p in tmp_path.iterdir()] == ["wing"]


_WRITER = """
import sys, time
from pathlib import Path
from handloom.files import staged_folder
with staged_folder(Path(sys.argv[1])) as staging:
    (staging / "half.stl").write_text("half a part")
    print(staging, flush=True)
    time.sleep(60)
"""


def _writer(target):
    """A process writing a package into a staging folder beside ``target``, stopped mid-way."""
    import subprocess
    import sys

    process = subprocess.Popen([sys.executable, "-c", _WRITER, str(target)],
                               stdout=subprocess.PIPE, text=True)  # fmt: skip
    staging = Path(process.stdout.readline().strip())
    assert staging.is_dir() and staging.name.endswith(".staging")
    return process, staging


def test_a_build_killed_outright_leaves_a_staging_folder_the_next_build_removes(tmp_path):
    """SIGKILL runs no cleanup: the staging folder stays until the next build beside it, which
    removes it; a staging folder whose writer still runs is never touched."""
    target = tmp_path / "package"
    killed, stale = _writer(target)
    killed.kill()
    killed.wait()
    assert stale.is_dir()  # nothing could clean up after a SIGKILL
    live, running = _writer(target)
    try:
        assert not stale.exists()  # the second writer's start swept the first one's folder
        with staged_folder(target) as staging:
            (staging / "a.txt").write_text("whole")
        assert running.is_dir() and (running / "half.stl").exists()  # live: kept
    finally:
        live.kill()
        live.wait()
    assert _tree(target) == {"a.txt": b"whole"}
    with staged_folder(target):
        pass
    assert sorted(p.name for p in tmp_path.iterdir()) == ["package"]
