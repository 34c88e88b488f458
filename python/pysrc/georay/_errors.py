"""The georay exception hierarchy: every library error is a `georay.Error` subclass.

Each class also derives from the builtin a Python user would catch for it (`FormatError` is a
`ValueError`, `IoError` an `OSError`, ...). The message is the one the `georay` CLI prints.
"""


class Error(Exception):
    """Base of every error georay raises for a failed operation."""


class IoError(Error, OSError):
    """A file could not be opened, read or written (the OS error is in the message)."""


class FormatError(Error, ValueError):
    """A file's content is malformed: truncated, corrupt or out of range (names file and record)."""


class UnsupportedError(Error, ValueError):
    """A well-formed file uses something georay does not support."""


class OutputError(Error, ValueError):
    """An output cannot or must not be written (a folder, not writable, one of the inputs)."""


class ConfigError(Error, ValueError):
    """A project or configuration value is wrong."""


class TimeOutOfRangeError(Error, ValueError):
    """A time query fell outside the trajectory's span."""


class DegenerateError(Error, ValueError):
    """Geometry too degenerate to give an answer (parallel rays, too few points...)."""


class InvalidInputError(Error, ValueError):
    """An argument is invalid (NaN, empty, wrong size)."""


class NoAdapterError(Error, RuntimeError):
    """backend="gpu" and no GPU adapter exists; the message says what to install."""


class GpuError(Error, RuntimeError):
    """A GPU operation failed (device lost, out of memory...)."""


__all__ = [
    "Error",
    "IoError",
    "FormatError",
    "UnsupportedError",
    "OutputError",
    "ConfigError",
    "TimeOutOfRangeError",
    "DegenerateError",
    "InvalidInputError",
    "NoAdapterError",
    "GpuError",
]
