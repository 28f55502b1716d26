"""The Studio: the whole pipeline in the browser (viser), a thin shell over the library.

Takes: a design file (or none), and clicks, drags and slider moves from any number of tabs.
Gives: the same design files and fabrication packages as the CLI, with one undo history over
rules, shape and sensor edits; a refused edit changes nothing.

Open ``state`` first (the document: every edit, undo and redo, with no browser); ``server`` puts
it on a viser scene shared by every tab and gives each tab a ``tab_view`` of its own (its panels,
selection, mode and camera, framed by ``camera``), each mode's panel (``grammar_panel``,
``shape_panel``, ``touch_panel``, ``make_panel``, ``simulate_panel``) written against
``panel_host``; ``scene`` keeps the meshes it sends; ``gate`` stands in front of the server when
it is served beyond loopback (a secret token in the address). The Simulate mode's trials run on
threads (``sim_runs``) into recordings (``sim_recording``, which reads task logs too), drawn by
``sim_view``.
"""
