"""Exceptions with one clear message that names the cause and the field.

The CLI catches :class:`OrniError` and prints ``orni-exudyn: error: <message>`` with exit
status 2 and no traceback.
"""
from __future__ import annotations


class OrniError(Exception):
    """Base class of every user-facing error of orni-exudyn."""


class DesignError(OrniError):
    """A wing design file is missing, malformed or non-physical.

    ``field`` is the dotted path of the offending entry (e.g. ``skin.thickness``).
    """

    def __init__(self, message: str, field: str | None = None, source: str | None = None):
        self.field = field
        self.source = source
        self.message = message
        #: every (field, message) of a file's errors reported at once (fem.design_schema)
        self.pairs = [(field, message)]
        where = ""
        if source:
            where += f"{source}: "
        if field:
            where += f"field '{field}': "
        super().__init__(where + message)


class InputError(OrniError):
    """A command-line or API option is out of range."""

    def __init__(self, message: str, field: str | None = None):
        self.field = field
        self.message = message
        super().__init__((f"option '{field}': " if field else "") + message)

    def renamed(self, field: str) -> "InputError":
        """The same error naming ``field`` (e.g. the CLI option of an API setting)."""
        return InputError(self.message, field)
