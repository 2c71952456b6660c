"""The one exception type for bad user input (files, parameters, scenarios).

Command-line tools turn it into a one-line message and a non-zero exit; nodes turn it into a status.
"""


class InputError(ValueError):
    """Input that cannot be used, with a message that says what is wrong and where."""
