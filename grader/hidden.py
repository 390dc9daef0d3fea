"""Hidden cases' inputs, drawn at grading time from a secret only the instructor holds.

A suite's public cases are fixed: ``check()`` shows them to the learner, on
the learner's own machine, and they must be the same there as when grading.
Its hidden cases draw their random inputs from :func:`rng`, whose seed mixes
the instructor's secret with the suite's and the case's names. The suite's
source (which every learner has: it ships with the course) then says what
*kind* of input a hidden case is, never which values it gets.

The secret comes from ``$GRADER_SECRET`` (the secret itself) or from
``$GRADER_SECRET_FILE`` (a file holding it, kept outside the course). Without
either, hidden cases still run, from a seed derived from a fixed development
string: anyone can reproduce those inputs, so that mode is for developing
the suites only, never for grading learners' work.

The learner's code never sees either variable: the sandboxed child gets an
environment of its own (``grader.sandbox``), and the secret file is hidden
from it.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

SECRET_ENV = "GRADER_SECRET"
SECRET_FILE_ENV = "GRADER_SECRET_FILE"
DEVELOPMENT_SECRET = "development only: this seed is public"


def read_secret_file(path: str | os.PathLike[str]) -> str:
    """The secret held in the file ``path`` (surrounding whitespace removed).

    Raises
    ------
    ValueError
        When the file cannot be read or holds no secret.
    """
    try:
        text = Path(path).read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"secret file must be a readable text file; got {path}: {exc}") from None
    if not text:
        raise ValueError(f"secret file must hold a secret; {path} is empty")
    return text


def secret() -> str | None:
    """The instructor's secret, or None when none is set (development mode).

    ``$GRADER_SECRET`` wins over ``$GRADER_SECRET_FILE``; both are read at each call,
    so a suite imported afresh for each grading run sees the current one.
    """
    value = os.environ.get(SECRET_ENV, "").strip()
    if value:
        return value
    path = os.environ.get(SECRET_FILE_ENV, "").strip()
    if path:
        return read_secret_file(path)
    return None


def mode() -> str:
    """``"secret"`` when hidden inputs come from the instructor's secret, else ``"development"``."""
    return "development" if secret() is None else "secret"


def seed(suite: str, key: int | str) -> int:
    """The seed of one hidden input: the secret, the suite and the key, hashed.

    Examples
    --------
    >>> seed("01_transformations_2d", 0) == seed("01_transformations_2d", 0)
    True
    >>> seed("01_transformations_2d", 0) != seed("01_transformations_2d", 1)
    True
    """
    if not isinstance(suite, str) or not suite:
        raise ValueError(f"suite must be a notebook name; got {suite!r}")
    if isinstance(key, bool) or not isinstance(key, int | str):
        raise ValueError(f"key must be an int or a str; got {key!r}")
    material = "\0".join((secret() or DEVELOPMENT_SECRET, suite, str(key)))
    return int.from_bytes(hashlib.sha256(material.encode()).digest()[:16], "big")


def rng(suite: str, key: int | str) -> np.random.Generator:
    """A generator for one hidden case's inputs, seeded from the secret.

    Parameters
    ----------
    suite : str
        The suite's notebook (``NOTEBOOK``), so two suites never share draws.
    key : int or str
        Which draw within the suite; the same key gives the same values.

    Returns
    -------
    numpy.random.Generator
        The same values for the same secret, suite and key; other values for
        another secret.

    Examples
    --------
    >>> a = rng("90_toy", 1).uniform(size=2)
    >>> b = rng("90_toy", 1).uniform(size=2)
    >>> bool((a == b).all())
    True
    """
    return np.random.default_rng(seed(suite, key))
