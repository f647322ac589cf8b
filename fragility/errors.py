"""The one exception type for bad user input.

Anything raised as :class:`UserInputError` reaches the user as a single line on stderr and exit
code 2 (see :mod:`fragility.cli`); every other exception is a bug and keeps its traceback.
"""


class UserInputError(Exception):
    """Bad input from the user: a malformed file, an unknown model, an out-of-range value."""
