"""Stage 3, shape: the cage-based deformation of an assembly, kept manufacturable.

Takes: an assembly (``handloom.parts``) and edits (lengthen, widen, thicken, taper, shear, bend,
move a control point), or a design file's shape section. Gives: a
:class:`~handloom.shape.control_points.Shape` (the cage's control points, joints settled so pins
stay round, every check passed) and the deformed parts, pins and cable paths through the
trilinear cage map.

Open ``edits`` first (an edit proposed, settled by ``joints``, checked by ``checks``);
``cage_map`` is the trilinear map, ``record`` reads and writes a design file's shape section.
"""
