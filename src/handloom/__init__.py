"""handloom: cable-driven, tactile-sensing robot hands, from grammar rules to manufacturing files.

The library is a pipeline of stages over plain data, one package each, in this order:

1. ``grammar``: rules as data → a design graph (``derivation``, ``design``);
2. ``parts``: the design graph → an assembly of placed components and printed parts;
3. ``shape``: cage edits → the deformed assembly, kept manufacturable;
4. ``knit``: sensor covers → stitch meshes, sensing matrices, knitout and DAT;
5. ``make``: everything → the fabrication package (``build``);
6. ``sim``: the built hand → a MuJoCo and URDF model to step (``sim.model``);

with ``paper`` (the paper's four hands), and ``studio`` and ``cli``, thin shells over the
library. Beside them: ``errors`` and ``files`` (atomic writes), under every stage, and
``design_file`` (the JSON a design is saved as), read on top of ``grammar``.
``docs/architecture.md`` draws the stages and the data between them.

This module is the public API of the grammar stage, re-exported for ``from handloom import ...``;
its ``apply_step``, ``applicable_steps`` and ``check_step`` also refuse steps whose parts would
collide (``parts.fitting_steps``), as the CLI and the Studio do.
"""

from handloom.errors import (
    DesignFileError,
    GrammarError,
    HandloomError,
    RuleNotApplicable,
    UnknownNode,
)
from handloom.grammar.derivation import Application, Change, derive
from handloom.grammar.design import Design, Joint, Node, Step, empty_design
from handloom.grammar.rules import Grammar, load_grammar, reference_grammar

# The steps a designer may take: the grammar's rules, and the parts they add must fit.
from handloom.parts.fitting_steps import StepCollides
from handloom.parts.fitting_steps import apply_fitting_step as apply_step
from handloom.parts.fitting_steps import check_fitting_step as check_step
from handloom.parts.fitting_steps import fitting_steps as applicable_steps

__all__ = [
    "Application",
    "Change",
    "Design",
    "DesignFileError",
    "Grammar",
    "GrammarError",
    "HandloomError",
    "Joint",
    "Node",
    "RuleNotApplicable",
    "Step",
    "StepCollides",
    "UnknownNode",
    "applicable_steps",
    "apply_step",
    "check_step",
    "derive",
    "empty_design",
    "load_grammar",
    "reference_grammar",
]
