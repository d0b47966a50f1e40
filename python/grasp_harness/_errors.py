"""The exceptions of grasp_harness (raised by its Rust extension)."""

from typing import Optional

__all__ = ["InputError", "InternalError"]


class InputError(ValueError):
    """Bad input: what the ``harness`` CLI exits 2 for.

    ``str(e)`` is the CLI's message (``file:line:column: field: message``);
    ``file``, ``line``, ``column`` and ``field`` say where, each ``None``
    when it does not apply (a dict has no lines; an array's ``field`` is its
    name with the index at fault, as ``normals[12, 1, 0]``).
    """

    def __init__(
        self,
        message: str,
        file: Optional[str] = None,
        line: Optional[int] = None,
        column: Optional[int] = None,
        field: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.field = field


class InternalError(RuntimeError):
    """A bug in grasp_harness (or an output that could not be written),
    never the input's fault: please report it with the message."""
