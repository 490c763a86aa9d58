"""The one error type that every reader raises on bad input.

The CLI turns a :class:`InputError` into a single line on stderr, so every message
names the file and what was expected against what was found.
"""

from __future__ import annotations

from os import PathLike


class InputError(ValueError):
    """Bad input: a file, a field or an argument that breaks the contract.

    Parameters
    ----------
    path : str or path-like or None
        The file the problem is in (``None`` for a non-file argument).
    what : str
        What is wrong, e.g. ``"data file size"``.
    expected, found : object, optional
        The expected and the found value; both appear in the message when given.
    """

    def __init__(
        self,
        path: str | PathLike | None,
        what: str,
        *,
        expected: object = None,
        found: object = None,
    ) -> None:
        self.path = None if path is None else str(path)
        self.what = what
        self.expected = expected
        self.found = found
        message = what if self.path is None else f"{self.path}: {what}"
        if expected is not None or found is not None:
            message += f" (expected {expected}, found {found})"
        super().__init__(message)
