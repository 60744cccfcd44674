"""The one error type for bad input: a file, a field, and what is wrong, on one line."""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """Bad input found before any simulation starts.

    ``str(err)`` is a single line: ``<file>: <field>: <message>``. The CLI prints it and exits 2.
    """

    def __init__(self, file: str | Path | None, field: str | None, message: str):
        self.file = str(file) if file is not None else "<input>"
        self.field = field or "<root>"
        self.message = " ".join(str(message).split())
        super().__init__(f"{self.file}: {self.field}: {self.message}")
