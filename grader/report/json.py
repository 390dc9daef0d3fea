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


def write(name: str, results: Sequence[SubmissionResult], path: str | Path) -> None:
    text = json.dumps(learner(name, results), indent=1, sort_keys=False, allow_nan=False)
    Path(path).write_text(text + "\n", encoding="utf-8")
