"""The one error a suite sees when the learner's function did not give an answer."""

from __future__ import annotations

KINDS = ("missing", "raised", "timeout", "crashed", "unsupported")
MAX_MRO = 16


def exception_names(exc_type: type) -> tuple[str, ...]:
    """The class names of ``exc_type`` and its bases, most derived first, without ``object``.

    Bounded to :data:`MAX_MRO` names, each an identifier of at most 100 characters.

    Examples
    --------
    >>> exception_names(ZeroDivisionError)
    ('ZeroDivisionError', 'ArithmeticError', 'Exception', 'BaseException')
    """
    names = [getattr(c, "__name__", "") for c in exc_type.__mro__[:MAX_MRO] if c is not object]
    return tuple(n for n in names if _valid_name(n))


def _valid_name(name: object) -> bool:
    return isinstance(name, str) and name.isidentifier() and len(name) <= 100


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
    exc_mro : sequence of str, optional
        For ``"raised"``: the class names of the exception and its bases, most
        derived first (``("LinAlgError", "ValueError", "Exception", ...)``), so
        that a suite expecting ``ValueError`` accepts a subclass.

    Examples
    --------
    >>> e = SubmissionError("raised", "f raised ValueError: no", exc_type="ValueError")
    >>> e.kind, e.exc_type, str(e)
    ('raised', 'ValueError', 'f raised ValueError: no')
    """

    def __init__(
        self,
        kind: str,
        message: str,
        *,
        exc_type: str | None = None,
        exc_mro: tuple[str, ...] | list[str] = (),
    ) -> None:
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}; got {kind!r}")
        super().__init__(message)
        self.kind = kind
        self.message = message
        self.exc_type = exc_type
        self.exc_mro = tuple(exc_mro)[:MAX_MRO]

    def __str__(self) -> str:
        return self.message

    def to_dict(self) -> dict[str, object]:
        """The plain-data form that crosses the process boundary."""
        return {
            "kind": self.kind,
            "exc_type": self.exc_type,
            "message": self.message,
            "exc_mro": list(self.exc_mro),
        }

    @classmethod
    def from_dict(cls, data: object) -> SubmissionError:
        """Rebuild from :meth:`to_dict`'s form; anything malformed is ``"crashed"``."""
        if (
            isinstance(data, dict)
            and data.get("kind") in KINDS
            and isinstance(data.get("message"), str)
            and isinstance(data.get("exc_type"), str | None)
        ):
            mro = data.get("exc_mro", [])
            if not isinstance(mro, list) or len(mro) > MAX_MRO or not all(map(_valid_name, mro)):
                mro = []  # a garbled hierarchy counts for nothing, the class name still does
            return cls(data["kind"], data["message"][:2000], exc_type=data["exc_type"], exc_mro=mro)
        return cls("crashed", "the notebook's process sent a malformed error")
