"""The errors handloom raises. Each message names what is wrong and where."""

from __future__ import annotations


class HandloomError(Exception):
    """Base of every error handloom reports to a user."""


class GrammarError(HandloomError):
    """A grammar file is malformed: the message names the file, the rule and the field."""


class DesignFileError(HandloomError):
    """A design file cannot be read: the message names the file, the JSON path and the problem."""


class RuleNotApplicable(HandloomError):
    """A rule does not apply at the given target with the given options; the message says why."""


class UnknownNode(HandloomError):
    """A node name does not exist in the design."""
