"""Exceptions raised for user mistakes (bad files, bad arguments)."""


class InputError(ValueError):
    """A user-supplied input is invalid.

    The message names the offending file and field path (for files) or the argument and the
    value (for API calls), so the user can fix it without reading a traceback. The CLI turns
    this exception into one line on stderr and exit status 2.
    """
