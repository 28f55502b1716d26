"""docs/simulation.md tells the truth: its command prints what it shows, and its Python runs."""

from __future__ import annotations

import os
import re
import shlex
import shutil

from typer.testing import CliRunner

from conftest import ROOT
from handloom.cli import app

PAGE = (ROOT / "docs" / "simulation.md").read_text()


def _check_picture(made):
    """The page's picture is what ``--png`` draws (within a small mean difference: renderers
    vary a little); HANDLOOM_UPDATE_DOCS=1 replaces it."""
    import numpy as np
    from PIL import Image

    shipped_path = ROOT / "docs" / "images" / "egg-sim.png"
    if os.environ.get("HANDLOOM_UPDATE_DOCS") == "1":
        shutil.copyfile(made, shipped_path)
    shipped = np.asarray(Image.open(shipped_path).convert("RGB"), dtype=float)
    fresh = np.asarray(Image.open(made).convert("RGB"), dtype=float)
    assert shipped.shape == fresh.shape
    assert np.abs(shipped - fresh).mean() < 1.0, "docs/images/egg-sim.png is stale: make docs"


def test_the_simulation_page_runs_as_written(tmp_path, monkeypatch):
    (tmp_path / "examples").mkdir()
    shutil.copy(ROOT / "examples" / "egg.json", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("COLUMNS", "200")
    blocks = re.findall(r"```console\n\$ (.*?)\n(.*?)```", PAGE, flags=re.S)
    assert len(blocks) == 2  # the export, then the video of what it wrote
    for command, expected in blocks:
        result = CliRunner().invoke(app, shlex.split(command)[1:], catch_exceptions=False)
        assert result.exit_code == 0, result.output
        assert result.output == expected
    assert (tmp_path / "build" / "egg.mp4").stat().st_size > 10_000
    _check_picture(tmp_path / "build" / "egg-sim.png")
    python = re.findall(r"```python\n(.*?)```", PAGE, flags=re.S)
    assert python
    for code in python:
        exec(compile(code, "docs/simulation.md", "exec"), {})


def test_every_number_the_page_gives_for_the_hardware_is_the_codes():
    from handloom.sim.hardware import CABLE, MOTOR, SPOOL, TIMESTEP

    assert f"{MOTOR.torque_limit:.2f} N·m" in PAGE
    assert f"{MOTOR.no_load_speed:.2f} rad/s" in PAGE
    assert f"{MOTOR.kp:.1f} N·m/rad" in PAGE
    assert f"{CABLE.axial_stiffness / 1000:.0f} kN" in PAGE
    assert f"{CABLE.pretension:.0f} N in each cable" in PAGE
    assert f"r = {SPOOL.radius * 1000:.0f} mm" in PAGE
    assert f"{TIMESTEP * 1000:.1f} ms" in PAGE
    from handloom.sim.hardware import PIN

    assert f"{MOTOR.gear_ratio:g} : 1" in PAGE
    assert f"{MOTOR.torque_constant:.2f} N·m/A" in PAGE
    assert f"{MOTOR.back_emf_damping:.2f} N·m per rad/s" in PAGE
    assert f"{MOTOR.reflected_inertia / SPOOL.radius**2:.1f} kg along the cable" in PAGE
    assert f"{MOTOR.torque_limit / MOTOR.back_emf_damping:.2f} rad/s" in PAGE
    assert f"{MOTOR.gear_friction:g} N·m at the horn" in PAGE
    assert f"μ = {CABLE.friction:g}, capstan" in PAGE
    assert f"μ = {PIN.friction:g} at the {PIN.radius * 1000:g} mm radius" in PAGE
