"""Stage 2, parts: the components as geometry, placed into an assembly and fused into the parts
a printer makes.

Takes: a design graph (``handloom.grammar``). Gives: an
:class:`~handloom.parts.assembly.Assembly` (every component placed, with its cage, knitting mesh
and kinematics, mating cage vertices shared), its cable routes, and the printed parts fused per
rigid body with their checks (watertight, one body, walls, printer fit, collisions, free joint
ranges).

Open ``assembly`` first; the components are ``component_library`` (the 13 built-ins, built in
``finger_components`` and ``palm_components``) and ``user_components`` (from an STL and a spec),
chosen per symbol by ``catalog``; sizes are in ``dimensions``.
"""
