"""The one error a suite sees when the learner's function did not give an answer."""

from __future__ import annotations

KINDS = ("missing", "raised", "timeout", "crashed", "unsupported")


class SubmissionError(Exception):
    """The learner's function gave no gradable answer.

    Parameters
    ----------
    kind : str
        One of ``"missing"`` (no such function), ``"raised"`` (it raised),
        ``"timeout"`` (it outlived its limit), ``"crashed"`` (the learner's
        process died) or ``"unsupported"`` (it returned something that is not
        plain data).
    message : str
        One line a learner can act on, e.g. ``"rotation_2d raised ValueError: bad theta"``.
    exc_type : str, optional
        For ``"raised"``: the class name of the exception (``"ValueError"``).

    Examples
    --------
    >>> e = SubmissionError("raised", "f raised ValueError: no", exc_type="ValueError")
    >>> e.kind, e.exc_type, str(e)
    ('raised', 'ValueError', 'f raised ValueError: no')
    """

    def __init__(self, kind: str, message: str, *, exc_type: str | None = None) -> None:
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}; got {kind!r}")
        super().__init__(message)
        self.kind = kind
        self.message = message
        self.exc_type = exc_type

    def __str__(self) -> str:
        return self.message

    def to_dict(self) -> dict[str, str | None]:
        """The plain-data form that crosses the process boundary."""
        return {"kind": self.kind, "exc_type": self.exc_type, "message": self.message}

    @classmethod
    def from_dict(cls, data: object) -> SubmissionError:
        """Rebuild from :meth:`to_dict`'s form; anything malformed is ``"crashed"``."""
        if (
            isinstance(data, dict)
            and data.get("kind") in KINDS
            and isinstance(data.get("message"), str)
            and isinstance(data.get("exc_type"), str | None)
        ):
            return cls(data["kind"], data["message"][:2000], exc_type=data["exc_type"])
        return cls("crashed", "the notebook's process sent a malformed error")
