"""Stage 4, knit: knitted sensor covers, from the shaped knitting mesh to machine programs.

Takes: a shaped assembly (``handloom.shape``) and a design file's sensors section (covers with
the sides they wrap, the gauge, the sensing stitches). Gives: per cover a flat pattern, a stitch
mesh (quads knit, pentagons shape), a two-layer sensing matrix, knitout and Shima Seiki DAT for
both layers checked on the virtual knitting machine, pattern pictures, and the sensor map from
read-out channel to place on the hand.

Open ``programs`` first (a design's covers, end to end); then ``cover`` (the pattern),
``stitch_mesh`` (with ``shaping``: how each course's edges move), ``sensor_matrix``, ``knitout``
and ``dat`` (the machine files: the DAT the reference back end writes, through
``carriage_passes`` and ``dat_raster``), ``virtual_machine``, and ``sensor_map`` (with
``printed_surface``: where the points lie on the printed hand).
"""
