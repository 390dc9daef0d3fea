"""``<submission>.json``: every case of every notebook of one learner."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from grader.results import SubmissionResult


def learner(name: str, results: Sequence[SubmissionResult]) -> dict[str, Any]:
    return {
        "submission": name,
        "total": sum(r.total for r in results),
        "max": sum(r.max for r in results),
        "notebooks": [r.to_dict() for r in results],
    }


def dumps(value: Any, *, inline: int = 6, depth: int = 0) -> str:
    """``value`` as JSON indented by one space a level, each value at depth ``inline`` on one line.

    For a learner's file that puts each case (a dict in a question's list of
    cases) on a line of its own. Python's own encoder indents in Python, a
    class of 12,000 notebooks' cases one object at a time; this indents only
    the few levels above the cases and leaves each case to the C encoder.

    Examples
    --------
    >>> print(dumps({"a": [{"b": 1, "c": [2, 3]}], "d": None}, inline=2))
    {
     "a": [
      {"b": 1, "c": [2, 3]}
     ],
     "d": null
    }
    """
    if depth >= inline or not isinstance(value, (dict, list)) or not value:
        return json.dumps(value, allow_nan=False)
    inner = "\n" + " " * (depth + 1)
    if isinstance(value, dict):
        items = [
            f"{json.dumps(str(k))}: {dumps(v, inline=inline, depth=depth + 1)}"
            for k, v in value.items()
        ]
        opening, closing = "{", "}"
    else:
        items = [dumps(v, inline=inline, depth=depth + 1) for v in value]
        opening, closing = "[", "]"
    return opening + inner + ("," + inner).join(items) + "\n" + " " * depth + closing


def write(name: str, results: Sequence[SubmissionResult], path: str | Path) -> None:
    Path(path).write_text(dumps(learner(name, results)) + "\n", encoding="utf-8")
