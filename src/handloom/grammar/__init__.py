"""Stage 1, grammar: the rules as data, and the design graphs that applying them builds.

Takes: a grammar file (TOML: components, symbols, palm rules on a grid, parametric finger rules;
the reference grammar is ``reference_grammar.toml`` here) and rule applications (steps).
Gives: a :class:`~handloom.grammar.design.Design`, the design graph with its exact canonical key,
and what can be applied next, or why a step does not apply; also counts of the design space,
random derivations, summaries and pictures of the graph.

Open ``derivation`` first (apply a step, list what applies); ``design`` is the graph it builds,
``rules`` loads and checks a grammar file, ``palm_grid`` is the palm's grid arithmetic.
"""
