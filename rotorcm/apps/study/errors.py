"""Errors of the parameter-study package."""

from __future__ import annotations

from rotorcm.errors import ParameterError, RotorcmError

__all__ = ["StudyFileError", "StudyResultsError"]


class StudyFileError(ParameterError):
    """A study file is malformed: names the field (dotted path), the value and what is allowed.

    Attributes
    ----------
    field : str
        Dotted path of the offending field, e.g. ``sweep[0].grid.steps``.
    value : object
        The rejected value.
    allowed : str
        What the field accepts.
    source : str
        The study file (path or ``<string>``).
    """

    def __init__(self, field: str, value: object, allowed: str, *, source: str = "<study>"
                 ) -> None:
        super().__init__(field, value, allowed)
        msg = f"study file {source}: invalid field {field}={value!r}: allowed {allowed}"
        self.args = (msg,)
        self.field, self.source = field, source

    def __str__(self) -> str:
        return str(self.args[0])


class StudyResultsError(RotorcmError):
    """A results dataset cannot be used (missing, written by another study, duplicated points)."""
