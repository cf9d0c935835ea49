"""The one error type that reaches a user as a single clear line (never a traceback)."""


class UserError(Exception):
    """Bad input from a person or a file: the message names the problem and where it is."""
