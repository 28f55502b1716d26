"""Stage 5, make: the fabrication package a builder works from.

Takes: a complete design with its shape and sensors (every stage before). Gives: a folder of
files (``parts/*.stl``, ``hand.glb``, ``bom.csv``, ``assembly.md`` with pictures, ``report.json``
and, with covers, ``knit/`` and ``sensor_map.json``), described by a
:class:`~handloom.make.package.BuildResult`; optionally sliced in PrusaSlicer.

Open ``build`` first; ``package`` is what a build made, ``bom`` and ``assembly_sheet`` write the
bill of materials and the sheet, ``hand_model`` and ``render`` make the model and pictures.
"""
