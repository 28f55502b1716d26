"""Stage 7, tasks: the paper's four tasks run on a simulated hand under tactile finite-state
controllers, with the same processing and the same controller a real hand would run.

Takes: a complete design (its file, or a build folder with ``sim/hand.xml`` and
``sensor_map.json``) and a task name. Gives: trials (a verdict and the state that failed), an
HDF5 log of each trial (``frame_count``, ``ts``, ``pressure`` and our own fields), a plot of
each finger's p_max like the paper's tactile figure, and a video.

Open ``trial`` first: it runs one seeded trial of a task on a hand. The rest, one concern a
module: ``interface`` (the :class:`~handloom.tasks.interface.Hand` protocol a controller drives:
motors, tactile frames, wrist), ``sim_hand`` (that protocol over the simulation),
``board_hand`` (the same with the read-out board's clock: frames scanned at its rate and read
once they have arrived over its link), ``tactile``
(the paper's processing: zero mean on the first frames, clip at 0, p_max per finger from the
sensor map), ``machine`` (a controller as data: states, transitions and thresholds read from a
TOML file, with clear errors), ``controller`` (runs a machine against a ``Hand``), ``scene``
(what a task scene is: objects, waypoints, randomisation, a success measure), ``hand_model``
(a design → the files a trial loads), ``arm_weld`` (the hand hung from the arm on a weld, for
scenes where what it holds rides with it), ``log`` (HDF5), ``plot``, ``video``, ``registry``
(the tasks by name).

Adding a task (each in its own module; nothing else changes but ``registry``):

1. Its **machine**: ``data/TASK.toml`` (package data), states, transitions, thresholds and wrist
   waypoints as ``docs/tasks.md`` describes; ``handloom task run`` checks it when it loads.
2. Its **scene builder**: a module ``tasks/TASK.py`` with a function
   ``build(spec, hand, rng) -> Scene`` (see :mod:`~handloom.tasks.scene`) that adds the
   objects to the hand's ``mujoco.MjSpec``, draws this trial's random values from ``rng``
   (object position and mass; the sensor noise and layer shift are drawn by the runner) and
   returns a :class:`~handloom.tasks.scene.Scene`: its waypoint frame, its ``monitor`` (called
   every physics step, e.g. to record the largest force on the egg) and its ``judge``.
3. Its **success measure**: the scene's ``judge(record) -> Verdict``, reading the trial record
   (the object's pose over time, the states entered, what ``monitor`` kept), saying why not.
4. Its **registration**: one :class:`~handloom.tasks.registry.Task` entry in
   ``registry.TASKS`` (name, what it needs of a hand, its builder, its machine file).
"""
