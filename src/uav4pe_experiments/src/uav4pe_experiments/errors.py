"""The one exception type for bad input to the experiments tools (files, names, values)."""


class InputError(Exception):
    """Bad input; the message says what was wrong and where (file, line or key) and is shown as one line."""
