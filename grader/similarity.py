"""Who copied: near-identical graded functions between learners, and copies of the reference.

Each learner's graded functions (the last definition of each name the suite
grades, docstring left out) are fingerprinted with copydetect's winnowing:
the code is tokenized (names become ``V`` and strings ``S``, so renaming
variables changes nothing; see :func:`normalized`), and hashes of every
:data:`K`-character window are winnowed to a few per :data:`WINDOW`-character
stretch.

A fingerprint that many learners share is what the assignment makes everyone
write (the stub's shape, ``np.asarray(x, dtype=float)``): as MOSS ignores
passages that appear in more than a set number of submissions, a fingerprint
found in more than :func:`common_limit` learners' code is boilerplate and is
not counted. What is left is each learner's own code, and two learners are
flagged when they share most of it:

- a **pair** when the fingerprints they share cover at least :data:`THRESHOLD`
  of *each* one's own code (so a short function copied into a long notebook,
  or a long one that happens to contain a short one, is not enough) and at
  least :data:`MIN_SHARED` characters of it: below about two full lines of
  filtered code, independent solutions of a one-line exercise coincide;
- a **copy of the reference** when the fingerprints of the learner's own code
  found in the reference functions of the same names (``graphics``, which
  every learner's machine holds for the demos) cover :data:`THRESHOLD` of it,
  with the same minimum.

The threshold of 0.7 leaves room for a copy with edits (a renamed helper, a
reordered line, a changed comment: the example class's copied pair keeps 95 %),
while honest solutions, with the common fingerprints removed, share next to
nothing: 0 % for every other pair of the example class. Without that removal,
learners who filled in the same released notebook share 91–97 % of their
graded code with each other, which is why it is removed.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib
import inspect
import io
import keyword
import os
import tokenize
from collections import Counter, defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations
from typing import Any

from grader.results import SubmissionResult

K = 25
WINDOW = 6
THRESHOLD = 0.7
MIN_SHARED = 60


def common_limit(learners: int) -> int:
    """How many learners may share a fingerprint before it counts as boilerplate.

    Examples
    --------
    >>> common_limit(9), common_limit(300)
    (3, 30)
    """
    return max(3, learners // 10)


def _function_sources(code: str, names: set[str]) -> dict[str, str]:
    """The last top-level definition of each name in ``code``, without its docstring."""
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return {}
    found: dict[str, str] = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.name in names:
            body = node.body
            if (
                body
                and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)
            ):
                body = body[1:]
            lines = code.splitlines()
            if body:
                start, end = body[0].lineno - 1, body[-1].end_lineno or body[-1].lineno
                found[node.name] = "\n".join(lines[start:end])
    return found


def learner_functions(path: str, names: set[str]) -> dict[str, str]:
    """The graded functions of one notebook file, read within the grader's size limits."""
    from grader import notebook as nb

    try:
        node = nb.read(path)
        cells, _ = nb.code_cells(node)
    except (nb.NotebookError, OSError, ValueError, RecursionError):
        return {}
    found: dict[str, str] = {}
    for cell in cells:
        found.update(_function_sources(cell.source, names))
    return found


def reference_functions(modules: Sequence[str], names: set[str]) -> dict[str, str]:
    """The reference's functions of those names, without docstrings."""
    found: dict[str, str] = {}
    for module_name in modules:
        try:
            module = importlib.import_module(module_name)
            code = inspect.getsource(module)
        except (ImportError, OSError, TypeError):
            continue
        for name, source in _function_sources(code, names).items():
            found.setdefault(name, source)
    return found


@dataclass(frozen=True)
class Fingerprint:
    """copydetect's winnowed fingerprints of one text: hashes and where each one starts."""

    hashes: frozenset[int]
    hash_idx: dict[int, list[int]]
    k: int = K


def normalized(code: str) -> str:
    r"""Python code as copydetect compares it: names ``V``, strings ``S``, no layout or comments.

    Python's own tokenizer does what copydetect does with Pygments, about five
    times faster (the class report of a large class spends its time here).
    Keywords stay, so the shape of the code counts and its names do not.

    Examples
    --------
    >>> normalized("total = f(x, 'a')  # sum\nreturn total")
    'V=V(V,S)returnV'
    """
    out = []
    skip = {tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT}
    try:
        for token in tokenize.generate_tokens(io.StringIO(code).readline):
            if token.type == tokenize.NAME:
                out.append(token.string if keyword.iskeyword(token.string) else "V")
            elif token.type == tokenize.STRING:
                out.append("S")
            elif token.type not in skip and token.type != tokenize.ENDMARKER:
                out.append(token.string)
    except (tokenize.TokenError, IndentationError, SyntaxError):
        pass
    return "".join(out)


def _kgram_hashes(text: str) -> list[int]:
    """A stable 63-bit hash of every :data:`K`-character window of ``text``.

    copydetect hashes with Python's ``hash()``, which is salted per process, so
    its fingerprints (and which ones winnowing keeps) would change from run to
    run; BLAKE2b makes the class report the same every time.
    """
    data = text.encode("utf-8")
    return [
        int.from_bytes(hashlib.blake2b(data[i : i + K], digest_size=8).digest(), "little") >> 1
        for i in range(len(data) - K + 1)
    ]


@functools.lru_cache(maxsize=4096)
def _fingerprint(code: str) -> Fingerprint:
    import numpy as np
    from copydetect.utils import winnow

    hashes = _kgram_hashes(normalized(code))
    if not hashes:
        return Fingerprint(frozenset(), {})
    selected, positions = winnow(np.array(hashes, dtype=np.int64), WINDOW, remove_duplicates=False)
    index: dict[int, list[int]] = {}
    for h, i in zip(selected.tolist(), positions.tolist(), strict=True):
        index.setdefault(h, []).append(i)
    return Fingerprint(frozenset(index), index)


def _own_share(mine: Any, theirs: set[int], common: set[int]) -> tuple[float, int]:
    """The share of ``mine``'s own (non-common) code found in ``theirs``, and its size.

    Sizes are characters of filtered code covered by fingerprints, as copydetect
    measures them (its ``get_copied_slices``).
    """
    own = {h for h in mine.hashes if h not in common}
    size = _covered(mine, own)
    if not size:
        return 0.0, 0
    covered = _covered(mine, own & theirs)
    return covered / size, covered


def _covered(fingerprint: Any, hashes: set[int]) -> int:
    """Characters of ``fingerprint``'s filtered code that the ``hashes`` cover."""
    import numpy as np
    from copydetect.utils import get_copied_slices

    positions = [i for h in hashes for i in fingerprint.hash_idx.get(h, ())]
    if not positions:
        return 0
    starts, ends = get_copied_slices(np.array(positions), fingerprint.k)
    return int(np.sum(ends - starts))


class Collector:
    """The class's graded functions, gathered a notebook at a time; :meth:`flagged` at the end.

    ``add`` reads one graded notebook's functions (and fingerprints them), so
    that the work can be done as results come in; the order of the adds does not
    matter, only each one's ``index`` (its row in the batch), and a learner's
    later row of the same notebook wins as in :func:`find`.
    """

    def __init__(self, suites_dir: str | None = None) -> None:
        from grader.suites import find_suites

        self.suites = find_suites(suites_dir)
        # notebook -> row index -> (learner, their graded functions)
        self._code: dict[str, dict[int, tuple[str, dict[str, str]]]] = defaultdict(dict)

    def add(self, index: int, submission: str, notebook: str | None, path: str | None) -> None:
        """Gather one graded notebook (a row without an error)."""
        suite = self.suites.get(notebook or "")
        if suite is None or not path:
            return
        functions = learner_functions(path, set(suite.questions))
        self._code[suite.notebook][index] = (submission, functions)
        if functions:
            _fingerprint(_joined(functions))

    def flagged(self) -> dict[str, Any]:
        """Flagged pairs and copies of the reference, as :func:`find` returns them."""
        pairs: list[dict[str, Any]] = []
        copies: list[dict[str, Any]] = []
        for notebook, rows in sorted(self._code.items()):
            suite = self.suites[notebook]
            names = set(suite.questions)
            code = dict(rows[i] for i in sorted(rows))
            prints = {
                learner: _fingerprint(_joined(functions))
                for learner, functions in code.items()
                if functions
            }
            counts = Counter(h for fp in prints.values() for h in fp.hashes)
            common = {h for h, n in counts.items() if n > common_limit(len(prints))}
            reference = reference_functions(suite.reference_modules, names)
            reference_print = _fingerprint(_joined(reference))
            for a, b in _candidates(prints, common):
                share_a, shared_a = _own_share(prints[a], prints[b].hashes, common)
                share_b, shared_b = _own_share(prints[b], prints[a].hashes, common)
                if min(share_a, share_b) >= THRESHOLD and min(shared_a, shared_b) >= MIN_SHARED:
                    pairs.append(
                        {
                            "notebook": notebook,
                            "a": a,
                            "b": b,
                            "similarity": min(share_a, share_b),
                            "functions": _side_by_side(code[a], code[b]),
                        }
                    )
            for learner, fingerprint in sorted(prints.items()):
                share, shared = _own_share(fingerprint, reference_print.hashes, common)
                if share >= THRESHOLD and shared >= MIN_SHARED:
                    copies.append(
                        {
                            "notebook": notebook,
                            "submission": learner,
                            "similarity": share,
                            "functions": [
                                {**f, "reference": f"{suite.reference_modules[0]}.{f['function']}"}
                                for f in _side_by_side(code[learner], reference)
                            ]
                            if suite.reference_modules
                            else [],
                        }
                    )
        return {
            "method": (
                f"copydetect winnowing (k = {K}, window {WINDOW}); fingerprints shared by more "
                f"than max(3, a tenth of the class) learners are boilerplate; flagged when the "
                f"rest shared covers at least {THRESHOLD:.0%} of each one's own code and at "
                f"least {MIN_SHARED} characters of it."
            ),
            "pairs": pairs,
            "reference": copies,
        }


def _joined(functions: dict[str, str]) -> str:
    return "\n\n".join(functions[n] for n in sorted(functions))


def find(
    results: Sequence[SubmissionResult],
    suites_dir: str | None = None,
    paths: dict[int, str] | None = None,
) -> dict[str, Any]:
    """Flagged pairs and copies of the reference among the graded notebooks.

    ``paths`` maps ``id(result)`` to the file to read where ``result.path`` is only
    a name (a notebook of an unpacked zip). Returns a dict with ``method`` (one
    sentence naming the rule and the threshold), ``pairs`` and ``reference``;
    each flagged entry lists the functions side by side.
    """
    collector = Collector(suites_dir)
    where = paths or {}
    for index, result in enumerate(results):
        if result.error is None:
            collector.add(
                index, result.submission, result.notebook, where.get(id(result), result.path)
            )
    return collector.flagged()


class InBackground:
    """A :class:`Collector` in a process of its own, at the lowest priority, fed as rows come in.

    The class report's similarity costs a large class most of a second after
    its last notebook: copydetect's import alone brings matplotlib and IPython
    (0.6 s), and every graded notebook is read again (about 1 ms each). In a
    process of its own at idle priority (``SCHED_IDLE``, else ``nice`` 19),
    that work fills the moments the grading leaves a CPU idle. :meth:`flagged`
    returns what :func:`find` would, or None when the process failed (the
    caller then does the work itself); while it waits, the process has a
    normal priority again (:meth:`hurry`).
    """

    ROWS_AT_ONCE = 50

    def __init__(self, suites_dir: str | None = None) -> None:
        import multiprocessing

        context = multiprocessing.get_context("spawn")
        self._queue = context.Queue()
        # Whatever is still queued when this process ends is not waited for.
        self._queue.cancel_join_thread()
        receive, send = context.Pipe(duplex=False)
        self._process = context.Process(
            target=_collect_in_background, args=(self._queue, send, suites_dir), daemon=True
        )
        self._process.start()
        send.close()
        self._receive = receive
        self._rows: list[tuple[int, str, str | None, str | None]] = []

    @property
    def pid(self) -> int | None:
        """The process's pid."""
        return self._process.pid

    def add(self, index: int, submission: str, notebook: str | None, path: str | None) -> None:
        """Queue one graded notebook (:meth:`Collector.add`); never waits.

        Rows go out :data:`ROWS_AT_ONCE` at a time: each hand-off wakes a thread of
        this process and the collecting process, which costs the grading more
        than the rows themselves.
        """
        self._rows.append((index, submission, notebook, path))
        if len(self._rows) >= self.ROWS_AT_ONCE:
            self._queue.put(self._rows)
            self._rows = []

    def flagged(self) -> dict[str, Any] | None:
        """Wait for the process's :meth:`Collector.flagged`; None if it failed."""
        from multiprocessing.connection import wait

        answer = None
        try:
            if self._rows:
                self._queue.put(self._rows)
                self._rows = []
            self._queue.put(None)
            self.hurry()
            wait([self._receive, self._process.sentinel])
            if self._receive.poll():
                kind, value = self._receive.recv()
                answer = value if kind == "flagged" else None
        except (EOFError, OSError):
            answer = None
        finally:
            self.close()
        return answer

    def hurry(self) -> None:
        """Give the process a normal priority again.

        It is waited for now; on a machine kept busy by other work, a process at
        idle priority might never finish.
        """
        try:
            os.sched_setscheduler(self._process.pid, os.SCHED_OTHER, os.sched_param(0))
        except (AttributeError, OSError):
            pass

    def close(self) -> None:
        """Stop the process (at once: nothing of it is kept)."""
        if self._process.is_alive():
            self._process.kill()
        self._process.join(timeout=10)
        self._receive.close()
        self._queue.close()


def _collect_in_background(queue: Any, send: Any, suites_dir: str | None) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the grading process handles Ctrl-C
    try:
        # Only the time no other process wants: a grading worker that wakes takes the CPU at
        # once (SCHED_IDLE), where a niced process would still hold it until its slice ends.
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    except (AttributeError, OSError):
        os.nice(19)
    try:
        collector = Collector(suites_dir)
        import copydetect.utils  # noqa: F401  (its import is most of the cost)

        while (rows := queue.get()) is not None:
            for row in rows:
                collector.add(*row)
        send.send(("flagged", collector.flagged()))
    except Exception as exc:  # noqa: BLE001  the grading process does the work instead
        send.send(("error", f"{type(exc).__name__}: {exc}"))


def _candidates(prints: dict[str, Any], common: set[int]) -> list[tuple[str, str]]:
    """The pairs of learners that share at least one fingerprint that is not boilerplate.

    Each such fingerprint is held by at most :func:`common_limit` learners, so this
    costs about the class's size times that limit, not the class's size squared.
    """
    holders: dict[int, list[str]] = defaultdict(list)
    for learner in sorted(prints):
        for h in prints[learner].hashes - common:
            holders[h].append(learner)
    pairs = {pair for held in holders.values() for pair in combinations(held, 2)}
    return sorted(pairs)


def _side_by_side(a: dict[str, str], b: dict[str, str]) -> list[dict[str, Any]]:
    """The functions both have, most similar first, each with its own similarity."""
    shown = []
    for name in sorted(set(a) & set(b)):
        fa, fb = _fingerprint(a[name]), _fingerprint(b[name])
        union = fa.hashes | fb.hashes
        if union:
            similarity = len(fa.hashes & fb.hashes) / len(union)
        else:  # too short for a fingerprint: the same tokens, or not
            similarity = float(normalized(a[name]) == normalized(b[name]))
        shown.append({"function": name, "similarity": similarity, "a": a[name], "b": b[name]})
    return sorted(shown, key=lambda f: -f["similarity"])
