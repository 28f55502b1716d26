"""A run's HDF5 log: one group per trial, named ``seed_S``, in the knitted-sensor community's
schema (``frame_count``, ``ts``, ``pressure``: the read-out frames as recorded from the real
board) plus our own fields. Written to a temporary file beside the target and renamed into place,
so a failed run leaves no partial file.

Each group holds:

- ``frame_count`` (N,) int: the frame's number from 0; ``ts`` (N,) float: its time (s);
  ``pressure`` (N, rows, columns) uint16: the raw frame, before processing;
- ``p_max`` (N, fingers) float: each finger's reading after the paper's processing
  (attribute ``fingers``: the sensor map's cover names, in column order);
- ``state`` (N,) int: the controller's state at that frame, an index into attribute
  ``state_names``; ``transitions``: (time, state index) of each state entered;
- ``motor_goals`` (N, motors) float (rad; attribute ``motors``);
- ``object_pose`` and ``flange_pose`` (N, 7): x, y, z (m), qw, qx, qy, qz;
- ``qpos`` (N, nq): MuJoCo's joint positions of the hand and the scene, and ``mount_pose``
  (N, 7): where the mount was at that frame (``flange_pose`` is the pose sent, reached over the
  next frame): with the design and the seed, they pose every body (the Studio replays them);
- ``hand_pose`` (N, 7): where the hand's root really was at that frame, read with
  ``object_pose`` (the judges measure slip between the two);
- attributes ``task``, ``hand``, ``seed``, ``success``, ``why``, ``failed_state`` (empty when
  the hand was turned away), ``refused`` (why, else empty), ``thresholds`` (JSON) and
  ``values`` (JSON: this trial's random draws).
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from handloom.tasks.trial import TrialResult


def _write_trial(group: object, result: TrialResult) -> None:
    import h5py

    assert isinstance(group, h5py.Group)
    ticks = result.ticks
    group.attrs.update({
        "task": result.task, "hand": result.hand, "seed": result.seed,
        "success": result.verdict.success, "why": result.verdict.why,
        "failed_state": result.failed_state or "", "refused": result.refused or "",
        "thresholds": json.dumps(result.thresholds),
        "values": json.dumps(result.values),
    })  # fmt: skip
    if not ticks:  # the hand was unfit: nothing ran
        return
    names = list(dict.fromkeys(s for _, s in result.transitions))
    group.create_dataset("frame_count", data=np.arange(len(ticks), dtype=np.int64))
    group.create_dataset("ts", data=np.array([t.time for t in ticks]))
    group.create_dataset(
        "pressure", data=np.stack([t.frame for t in ticks]).astype(np.uint16), compression="gzip"
    )
    p_max = group.create_dataset("p_max", data=np.stack([t.p_max for t in ticks]))
    p_max.attrs["fingers"] = result.fingers
    group.create_dataset("state", data=np.array([names.index(t.state) for t in ticks]))
    group.attrs["state_names"] = names
    group.create_dataset("transitions", data=np.array(
        [(time, names.index(s)) for time, s in result.transitions], dtype=np.float64))  # fmt: skip
    goals = group.create_dataset(
        "motor_goals", data=np.array([[t.goals[m] for m in result.motors] for t in ticks])
    )
    goals.attrs["motors"] = result.motors
    group.create_dataset("object_pose", data=result.object_pose)
    group.create_dataset("flange_pose", data=np.stack([t.flange for t in ticks]))
    if len(result.qpos) == len(ticks):
        group.create_dataset("qpos", data=result.qpos, compression="gzip")
        group.create_dataset("mount_pose", data=result.mount_pose)
    if len(result.hand_pose) == len(ticks):
        group.create_dataset("hand_pose", data=result.hand_pose)


def write_log(path: Path, results: list[TrialResult]) -> None:
    import h5py

    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["trials"] = [f"seed_{r.seed}" for r in results]
            for result in results:
                _write_trial(f.create_group(f"seed_{result.seed}"), result)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
