"""Errors that reach the user: each names the file, the field and the reason."""

from __future__ import annotations


class InputError(Exception):
    """Bad user input: a file, a field in it, and why it is wrong.

    The CLI prints ``fastbowl: error: <file>: <field>: <reason>`` and exits with status 2,
    having written nothing.
    """

    def __init__(self, source: str | None, field: str | None, reason: str):
        self.source = source
        self.field = field
        self.reason = reason
        parts = [p for p in (source, field) if p]
        super().__init__(": ".join(parts + [reason]))
