"""Errors raised by stancelab.

Every bad input raises a :class:`StanceError` (a ``ValueError``) whose message names the contact
and the field; solver trouble raises :class:`SolverError` with the solver's own status.
"""

from __future__ import annotations


class StanceError(ValueError):
    """Invalid input: a contact, stance, wrench or wrench neighbourhood that makes no sense."""


class NotUpwardError(StanceError):
    """A method that needs upward-pointing cones (Lemma 3.2, the appendix sweep) met one that is not.

    ``contact`` is the index of the offending contact; ``feasible_strip`` (the LPs of Theorem 1)
    handles every stance and is the method to use instead.
    """

    def __init__(self, message: str, contact: int):
        super().__init__(message)
        self.contact = contact


class SolverError(RuntimeError):
    """A solver failed for a reason other than infeasibility or unboundedness.

    ``status`` and ``message`` are the solver's own.
    """

    def __init__(self, message: str, status: object = None, solver: str = ""):
        super().__init__(f"{solver}: {message} (status {status!r})" if solver else message)
        self.status = status
        self.solver = solver
