"""Stage 6, sim: every complete design as a MuJoCo model, and as URDF for the ROS side.

Takes: what a build computes (the deformed parts, pins, joints with their free ranges, routed
cables, the bill of materials' numbers and the sensor map). Gives: a
:class:`~handloom.sim.model.SimModel` (plain data, SI units), written as ``sim/hand.xml``
(MJCF), ``sim/hand.urdf`` and ``sim/meshes/*.stl`` by :mod:`~handloom.sim.export`, and a
:class:`~handloom.sim.hand.SimHand` to step it: motor goals in, joint angles, cable tensions and
read-out frames out.

Open ``model`` first; ``hardware`` holds every number of the motors, cables and sensors with
its source, ``cables`` turns routed paths into tendons, ``collision`` makes the convex pieces,
``touch`` the sensing sites, ``mjcf`` and ``urdf`` write the files, ``readout`` makes frames,
``render`` draws offscreen, ``motion`` plans the motors' goals (every joint closing and
opening), ``video`` films that, and ``in_build`` is the build's last stage (``sim/``, its
pictures and the assembly sheet's section).
"""

import os

# Offscreen drawing without a display: MuJoCo reads this when it is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")
