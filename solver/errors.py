"""Exceptions of the solver package."""

from __future__ import annotations


class SolverError(Exception):
    """Base class of every error raised by :mod:`solver`."""


class ParameterError(SolverError, ValueError):
    """A model parameter or a step input is invalid (names the field and the value)."""


class ConvergenceError(SolverError):
    """A time step did not converge; the solver state is left as it was before the step."""


class InputError(SolverError, ValueError):
    """Gait input data could not be read or is inconsistent (names the file and the place)."""
