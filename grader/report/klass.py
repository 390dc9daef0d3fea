"""``class.json`` and ``class.html``: the instructor's view of the whole class.

Per notebook: the distribution of totals (a histogram drawn as inline SVG, so
the page opens as a plain file with no network), and per question the share
of rows with full, partial and zero points and the cases failed most often,
each with one example of expected against got. For the class: the rows that
timed out, ran out of memory, were stopped by the sandbox or could not be
read, the grading time of every row, and (from :mod:`grader.similarity`) the
pairs of learners whose code is near-identical and the learners whose code
is a copy of the reference. It reads results, nothing else.
"""

from __future__ import annotations

import html
import json
import math
from collections import Counter, defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from grader.report.text import number
from grader.results import SubmissionResult

BINS = 10
COMMON_FAILURES = 3
_KINDS = {
    "timeout": "timed out",
    "memory": "ran out of memory",
    "sandbox": "stopped by the sandbox",
    "unreadable": "could not be graded",
}


def _troubles(result: SubmissionResult) -> list[tuple[str, str]]:
    """What went wrong in one row, as (kind, the first message that says so)."""
    found: dict[str, str] = {}
    if result.error:
        found["unreadable"] = result.error
    texts = list(result.warnings) + [c.message for c in result.cases if not c.passed]
    for text in texts:
        lower = text.lower()
        if "timed out" in lower or "time budget" in lower or "did not finish within" in lower:
            found.setdefault("timeout", text)
        if "memory" in lower:
            found.setdefault("memory", text)
        if any(
            word in lower
            for word in ("sigsys", "killed by", "ended the notebook's process", "crashed")
        ):
            found.setdefault("sandbox", text)
    return [(kind, found[kind]) for kind in _KINDS if kind in found]


def _histogram(totals: Sequence[float], maximum: float) -> dict[str, list[float]]:
    """Counts of totals in :data:`BINS` equal bins from 0 to ``maximum`` (the last one closed)."""
    top = maximum if maximum > 0 else 1.0
    edges = [top * i / BINS for i in range(BINS + 1)]
    counts = [0] * BINS
    for total in totals:
        counts[min(BINS - 1, max(0, int(math.floor(total / top * BINS))))] += 1
    return {"edges": edges, "counts": counts}


def _median(values: Sequence[float]) -> float | None:
    ordered = sorted(values)
    if not ordered:
        return None
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else (ordered[middle - 1] + ordered[middle]) / 2


def summary(
    results: Sequence[SubmissionResult], similar: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Everything ``class.html`` shows, as plain data (written as ``class.json``)."""
    by_notebook: dict[str, list[SubmissionResult]] = defaultdict(list)
    for result in results:
        if result.notebook is not None:
            by_notebook[result.notebook].append(result)
    notebooks = []
    for notebook in sorted(by_notebook):
        rows = by_notebook[notebook]
        maximum = max((r.max for r in rows), default=0.0)
        totals = [r.total for r in rows]
        questions: dict[str, dict[str, Any]] = {}
        failures: dict[str, Counter[str]] = defaultdict(Counter)
        examples: dict[tuple[str, str], dict[str, Any]] = {}
        for result in rows:
            for q in result.questions:
                entry = questions.setdefault(
                    q.question,
                    {
                        "question": q.question,
                        "points": q.points,
                        "full": 0,
                        "partial": 0,
                        "zero": 0,
                    },
                )
                kind = (
                    "full"
                    if q.passed == len(q.cases) and q.cases
                    else ("zero" if q.passed == 0 else "partial")
                )
                entry[kind] += 1
                for case in q.cases:
                    if not case.passed:
                        failures[q.question][case.case] += 1
                        examples.setdefault(
                            (q.question, case.case),
                            {
                                "submission": result.submission,
                                "message": case.message,
                                "input": case.input,
                                "expected": case.expected,
                                "got": case.got,
                            },
                        )
        for name, entry in questions.items():
            graded = entry["full"] + entry["partial"] + entry["zero"]
            for kind in ("full", "partial", "zero"):
                entry[f"{kind}_share"] = entry[kind] / graded if graded else 0.0
            entry["failing_cases"] = [
                {"case": case, "count": count, **examples[(name, case)]}
                for case, count in failures[name].most_common(COMMON_FAILURES)
            ]
        notebooks.append(
            {
                "notebook": notebook,
                "rows": len(rows),
                "max": maximum,
                "mean": sum(totals) / len(totals) if totals else None,
                "median": _median(totals),
                "histogram": _histogram(totals, maximum),
                "questions": list(questions.values()),
            }
        )
    trouble = [
        {"submission": r.submission, "notebook": r.notebook, "kind": kind, "detail": detail}
        for r in results
        for kind, detail in _troubles(r)
    ]
    seconds = [
        {"submission": r.submission, "notebook": r.notebook, "seconds": r.seconds} for r in results
    ]
    return {
        "rows": len(results),
        "learners": len({r.submission for r in results}),
        "notebooks": notebooks,
        "trouble": trouble,
        "seconds": seconds,
        "similar": similar or {"pairs": [], "reference": []},
    }


def write(data: dict[str, Any], out: str | Path) -> None:
    """``class.json`` and ``class.html`` into the folder ``out``."""
    out = Path(out)
    (out / "class.json").write_text(
        json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8"
    )
    (out / "class.html").write_text(page(data), encoding="utf-8")


# -- the page ----------------------------------------------------------------

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em; color: #222; max-width: 70em; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #ccc; padding: 4px 8px; vertical-align: top; text-align: left; }
th { background: #f3f3f3; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
pre { margin: 0; font-size: 90%; white-space: pre-wrap; max-width: 40em; }
.bar { display: inline-block; height: 0.9em; vertical-align: middle; }
.full { background: #2da44e; } .partial { background: #d4a72c; } .zero { background: #cf222e; }
.code { display: flex; gap: 1em; } .code pre { flex: 1; background: #f6f8fa; padding: 0.5em; }
"""


def _seconds(value: float | None) -> str:
    return "" if value is None else f"{value:.2f}"


def _e(value: Any) -> str:
    return html.escape("" if value is None else str(value))


def _svg_histogram(histogram: dict[str, list[float]]) -> str:
    counts, edges = histogram["counts"], histogram["edges"]
    width, height, pad = 420, 160, 24
    tallest = max(counts) or 1
    step = (width - 2 * pad) / len(counts)
    bars = []
    for i, count in enumerate(counts):
        h = (height - 2 * pad) * count / tallest
        x, y = pad + i * step, height - pad - h
        bars.append(
            f'<rect x="{x:.1f}" y="{y:.1f}" width="{step - 2:.1f}" height="{h:.1f}" '
            f'fill="#0969da"><title>{number(edges[i])}–{number(edges[i + 1])}: {count}</title>'
            "</rect>"
        )
        if count:
            bars.append(
                f'<text x="{x + step / 2 - 1:.1f}" y="{y - 3:.1f}" font-size="10" '
                f'text-anchor="middle">{count}</text>'
            )
    labels = "".join(
        f'<text x="{pad + i * step:.1f}" y="{height - 8}" font-size="10" '
        f'text-anchor="middle">{number(edges[i])}</text>'
        for i in range(0, len(edges), 2)
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'role="img" aria-label="distribution of totals">{"".join(bars)}{labels}</svg>'
    )


def _question_rows(questions: list[dict[str, Any]]) -> str:
    rows = []
    for q in questions:
        bars = "".join(
            f'<span class="bar {kind}" style="width: {100 * q[f"{kind}_share"]:.1f}px" '
            f'title="{kind}: {q[kind]}"></span>'
            for kind in ("full", "partial", "zero")
        )
        failing = "".join(
            f"<li><code>{_e(f['case'])}</code> failed by {f['count']}: {_e(f['message'])}"
            + (
                f"<br>e.g. {_e(f['submission'])}: <code>{_e(f['input'])}</code> expected "
                f"<code>{_e(f['expected'])}</code>, got <code>{_e(f['got'])}</code>"
                if f.get("expected") is not None or f.get("got") is not None
                else ""
            )
            + "</li>"
            for f in q["failing_cases"]
        )
        rows.append(
            f"<tr><td><code>{_e(q['question'])}</code></td><td class=n>{number(q['points'])}</td>"
            f"<td>{bars}</td><td class=n>{q['full']}</td><td class=n>{q['partial']}</td>"
            f"<td class=n>{q['zero']}</td><td><ul>{failing}</ul></td></tr>"
        )
    return (
        "<table><tr><th>question</th><th>points</th><th>share</th><th>full</th>"
        "<th>partial</th><th>zero</th><th>most common failing cases</th></tr>"
        + "".join(rows)
        + "</table>"
    )


def _similar(similar: dict[str, Any]) -> str:
    parts = [f"<p>{_e(similar.get('method', ''))}</p>"]
    for pair in similar.get("pairs", []):
        parts.append(
            f"<h3>{_e(pair['a'])} and {_e(pair['b'])}: <code>{_e(pair['notebook'])}</code>, "
            f"{100 * pair['similarity']:.0f} % of their code in common</h3>"
        )
        for f in pair["functions"]:
            parts.append(
                f"<p><code>{_e(f['function'])}</code> ({100 * f['similarity']:.0f} %)</p>"
                f'<div class="code"><pre>{_e(f["a"])}</pre><pre>{_e(f["b"])}</pre></div>'
            )
    for copy in similar.get("reference", []):
        parts.append(
            f"<h3>{_e(copy['submission'])}: <code>{_e(copy['notebook'])}</code> copies the "
            f"reference ({100 * copy['similarity']:.0f} %)</h3>"
        )
        for f in copy["functions"]:
            parts.append(
                f"<p><code>{_e(f['function'])}</code> against <code>{_e(f['reference'])}</code> "
                f"({100 * f['similarity']:.0f} %)</p>"
                f'<div class="code"><pre>{_e(f["a"])}</pre><pre>{_e(f["b"])}</pre></div>'
            )
    if len(parts) == 1:
        parts.append("<p>No pair of learners and no copy of the reference over the threshold.</p>")
    return "".join(parts)


def page(data: dict[str, Any]) -> str:
    """The class report as one self-contained HTML page."""
    body = [
        "<h1>The class</h1>",
        f"<p>{data['learners']} learner(s), {data['rows']} notebook(s) graded.</p>",
    ]
    for nb in data["notebooks"]:
        body.append(f"<h2><code>{_e(nb['notebook'])}</code></h2>")
        mean = "–" if nb["mean"] is None else number(nb["mean"])
        median = "–" if nb["median"] is None else number(nb["median"])
        body.append(
            f"<p>{nb['rows']} submission(s); mean {mean}, median {median} of "
            f"{number(nb['max'])} points.</p>"
        )
        body.append(_svg_histogram(nb["histogram"]))
        body.append(_question_rows(nb["questions"]))
    body.append("<h2>Needs a look</h2>")
    if data["trouble"]:
        body.append(
            "<table><tr><th>submission</th><th>notebook</th><th>what</th><th>detail</th></tr>"
            + "".join(
                f"<tr><td>{_e(t['submission'])}</td><td>{_e(t['notebook'])}</td>"
                f"<td>{_e(_KINDS[t['kind']])}</td><td>{_e(t['detail'])}</td></tr>"
                for t in data["trouble"]
            )
            + "</table>"
        )
    else:
        body.append("<p>Nothing timed out, ran out of memory, tripped the sandbox or failed.</p>")
    body.append("<h2>Similar code</h2>")
    body.append(_similar(data["similar"]))
    body.append("<h2>Grading time</h2><table><tr><th>submission</th><th>notebook</th><th>s</th>")
    body.append(
        "".join(
            f"<tr><td>{_e(s['submission'])}</td><td>{_e(s['notebook'])}</td>"
            f"<td class=n>{_seconds(s['seconds'])}</td></tr>"
            for s in data["seconds"]
        )
        + "</table>"
    )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>Class report</title><style>{STYLE}</style></head><body>"
        + "".join(body)
        + "</body></html>\n"
    )
