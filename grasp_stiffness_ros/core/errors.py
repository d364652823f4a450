"""Exceptions of the numerical core."""
from __future__ import annotations


class GraspConfigError(ValueError):
    """
    A configuration value is invalid.

    The message always starts with the parameter's full name, e.g.
    ``contacts.f1.fingertip_radii: every radius must be > 0 (got [0.01, -0.01, 0.01])``.
    """

    def __init__(self, parameter: str, problem: str) -> None:
        self.parameter = parameter
        self.problem = problem
        super().__init__(f'{parameter}: {problem}')
