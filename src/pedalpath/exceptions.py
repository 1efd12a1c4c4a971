"""Exceptions shared by the whole package.

:class:`DesignError` is the one error a *user* can cause (a bad design file, an
impossible path, a constraint nothing satisfies).  It subclasses ``ValueError``
so library callers can catch it as such; the command line turns it into one
readable line and exit status 2.
"""

from __future__ import annotations


class DesignError(ValueError):
    """Bad user input: names the field, the value and what was expected.

    Parameters
    ----------
    message : str
        One sentence, ``"<field>: <what is wrong>; expected <what>"``.
    field : str, optional
        Dotted name of the offending design-file key (``"paths[2].points"``).
    """

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class SimulationError(RuntimeError):
    """A simulation stopped because its state became meaningless (NaN, blow-up,
    the linkage cannot close); the message carries the diagnosis."""


class Cancelled(RuntimeError):
    """A job was cancelled: its ``cancel()`` predicate returned true at a stage boundary.

    Raised by the job layer (:func:`pedalpath.jobs.check_cancel`, re-exported as
    ``pedalpath.jobs.Cancelled``) and by any core loop that polls a ``cancel`` predicate
    (which imports it from here, never from the job layer)."""
