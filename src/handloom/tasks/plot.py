"""A trial's tactile figure, like the paper's: each finger's p_max against time, the thresholds,
and the state changes marked and named."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from handloom.errors import HandloomError
from handloom.files import write_bytes_atomic
from handloom.tasks.trial import TrialResult


class TaskPlotError(HandloomError):
    """A trial with nothing to plot."""


def plot_trial(result: TrialResult, path: Path) -> None:
    if not result.ticks:
        raise TaskPlotError(f"nothing to plot: {result.verdict.why}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    times = np.array([t.time for t in result.ticks])
    p_max = np.stack([t.p_max for t in result.ticks])
    figure, axes = plt.subplots(figsize=(8, 3.6), dpi=120)
    for k, finger in enumerate(result.fingers):
        axes.plot(times, p_max[:, k], label=finger, linewidth=1.4)
    for name, level in result.thresholds.items():
        axes.axhline(level, color="black", linestyle="--", linewidth=0.9)
        axes.annotate(f"{name} threshold", (times[0], level), xytext=(2, 2),
                      textcoords="offset points", fontsize=7)  # fmt: skip
    top = max(float(p_max.max()), *result.thresholds.values(), 1.0) * 1.15
    for time, state in result.transitions[1:]:
        axes.axvline(time, color="grey", linewidth=0.6)
        axes.text(time, top, f" {state}", rotation=90, va="top", fontsize=7, color="dimgrey")
    axes.set_ylim(0, top * 1.25)
    axes.set_xlabel("time (s)")
    axes.set_ylabel("p_max (raw, zeroed)")
    verdict = "success" if result.verdict.success else "failure"
    axes.set_title(f"{result.task} on {result.hand}, seed {result.seed}: {verdict}", fontsize=9)
    axes.legend(loc="upper left", fontsize=7, ncols=len(result.fingers))
    figure.tight_layout()
    buffer = io.BytesIO()
    suffix = Path(path).suffix.lower().lstrip(".") or "png"
    figure.savefig(buffer, format=suffix)
    plt.close(figure)
    write_bytes_atomic(Path(path), buffer.getvalue())
