"""``python -m handloom.cli``: the same as the ``handloom`` command, for a checkout without the
console script on ``PATH``."""

from handloom.cli import main

main()
