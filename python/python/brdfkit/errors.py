"""The exceptions brdfkit raises.

Every error is a :class:`brdfkit.Error` carrying the library's one-line message (it names
the file, the field or the argument, and what was expected). Each kind also derives from the
built-in exception a Python caller would expect, so ``except ValueError`` and
``except OSError`` work too:

=================  ==============  =====================================================
class              also a          raised for
=================  ==============  =====================================================
ArgumentError      ValueError      an unknown model, variant or parameter, a value out of
                                   range, an array of the wrong shape or dtype, a
                                   non-unit direction, a NaN (naming the first bad row)
DataError          ValueError      a malformed or inconsistent data file
LimitError         ValueError      a size over a documented limit (``max_samples``, ...)
FileError          OSError         a file that cannot be read or written
EncodeError        OSError         an encoder (PNG, OpenEXR, JSON) that failed
SolverError        RuntimeError    an optimizer that failed, or no usable start
=================  ==============  =====================================================
"""

from __future__ import annotations

__all__ = [
    "Error",
    "ArgumentError",
    "DataError",
    "LimitError",
    "FileError",
    "EncodeError",
    "SolverError",
]


class Error(Exception):
    """Base class of every brdfkit error; ``kind`` names the library's error kind."""

    kind: str = "error"


class ArgumentError(Error, ValueError):
    """A value handed to brdfkit cannot be used (parameter, argument, array)."""

    kind = "argument"


class DataError(Error, ValueError):
    """Data read from a file or given as samples is malformed, inconsistent or not finite."""

    kind = "data"


class LimitError(Error, ValueError):
    """A size taken from a file header or an argument is over a documented limit."""

    kind = "limit"


class FileError(Error, OSError):
    """The operating system could not read or write a file."""

    kind = "io"


class EncodeError(Error, OSError):
    """An encoder (PNG, OpenEXR, JSON) could not produce its output."""

    kind = "encode"


class SolverError(Error, RuntimeError):
    """An optimizer failed, or no start produced a usable result."""

    kind = "solver"
