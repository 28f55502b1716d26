"""handloom: cable-driven, tactile-sensing robot hands, from grammar rules to manufacturing files.

The library is a pipeline of small stages over plain data: a grammar (``grammar``), a derivation
(``derivation``) that builds a design graph (``design``), stored in design files
(``design_file``). The CLI (``cli``) is a thin shell over these.
"""

from handloom.derivation import (
    Application,
    Change,
    applicable_steps,
    apply_step,
    check_step,
    derive,
)
from handloom.design import Design, Joint, Node, Step, empty_design
from handloom.errors import (
    DesignFileError,
    GrammarError,
    HandloomError,
    RuleNotApplicable,
    UnknownNode,
)
from handloom.grammar import Grammar, load_grammar, reference_grammar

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
    "UnknownNode",
    "applicable_steps",
    "apply_step",
    "check_step",
    "derive",
    "empty_design",
    "load_grammar",
    "reference_grammar",
]
