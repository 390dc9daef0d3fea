"""The ``submission`` fixture over a sandboxed child: calls, restarts and the notebook's budget.

:class:`SandboxSubmission` answers each call of a test (see
:mod:`grader.submission`) by a request to a child (:mod:`grader.channel`)
behind the walls of :mod:`grader.isolation`, and decides what a failure costs:
a call that times out fails the rest of its question's cases at once and the
next question gets a fresh child; a cell that hangs or kills the child is
skipped from then on; past the notebook's budget every call fails at once.
"""

from __future__ import annotations

import atexit
import os
import time
from collections.abc import Sequence
from typing import Any

from grader import isolation, wire
from grader.channel import ChildProcess, Dead, Deadline, Garbled, OutOfBudget, Timeout, TooLarge
from grader.errors import SubmissionError
from grader.isolation import ALIASES, MODES, Limits, SandboxError
from grader.notebook import Bring, Cell
from grader.submission import Call, Submission


def _cell_warning(cell: Cell, error: dict[str, Any]) -> str:
    line = error.get("line")
    where = cell.where + (f", line {line}" if isinstance(line, int) else "")
    message = str(error.get("message", ""))[:300]
    if error.get("exc_type") == "SystemExit":
        return f"{where}: called exit ({message}); the cells after it were still run"
    return f"{where} raised {message}"


def _bring_failed(bring: Bring) -> str:
    return (
        f"bringing the functions of {bring.notebook} into this notebook did not finish "
        "(the notebook's process was stopped)"
    )


def _message(call: Call) -> dict[str, Any]:
    """The request that asks the child for ``call``; only plain data can be sent."""
    try:
        return {
            "op": "call",
            "name": call.name,
            "args": wire.encode(list(call.args)),
            "kwargs": wire.encode(dict(call.kwargs)),
        }
    except wire.UnsupportedValue as exc:
        raise TypeError(
            f"the suite passed {exc} to {call.name}; only plain data can be sent"
        ) from None


class SandboxSubmission(Submission):
    """The ``submission`` fixture over a sandboxed child running the notebook's cells.

    The child starts at the first call; a call that times out kills it, fails
    the rest of that question's cases at once, and the next question gets a
    fresh child (cells re-run). A cell that hangs or kills the child is
    skipped from then on, with a warning. ``deadline`` (a ``time.monotonic()``
    time) ends the notebook's whole budget: past it, every call fails at once.
    ``cells`` may begin with the cells of the learner's other notebooks, each
    notebook's followed by a :class:`~grader.notebook.Bring` of its functions
    (:mod:`grader.mine`).
    """

    def __init__(
        self,
        cells: Sequence[Cell | Bring],
        *,
        limits: Limits | None = None,
        hide: Sequence[str] = (),
        sandbox: str | None = None,
        prestart: bool = True,
        deadline: float | None = None,
        ahead: bool = False,
    ) -> None:
        super().__init__()
        limits = limits if limits is not None else Limits()
        self._end = float("inf") if deadline is None else deadline
        self._budget_text: str | None = None
        self.sandbox = ALIASES.get(sandbox, sandbox) if sandbox else isolation.method()
        if self.sandbox not in MODES:
            raise ValueError(f"sandbox must be one of {', '.join(MODES)}; got {self.sandbox!r}")
        self._keep_read = self.sandbox == "fallback" and isolation.HOST.fallback_needs()[1]
        # What the first child reports; until then, what a probe child here got.
        self.walls: tuple[str, ...] = ()
        self.missing: dict[str, str] = {}
        self._cells = list(cells)
        self._limits = limits
        self._hide = list(hide)
        self._child: ChildProcess | None = None
        self._skip: set[tuple[str | None, int]] = set()
        self._warned: set[tuple[str | None, int]] = set()
        self._brought_warned: set[str] = set()
        self._timed_out: tuple[str | None, str] | None = None
        self._starts = 0
        self.sandbox_error: str | None = None
        # With ``ahead``, the child this process forked at the end of the last notebook (its
        # walls up while that notebook's report went out) is this one's first, if its walls
        # are the ones this notebook gets; and closing forks one for the next.
        self._signature = (
            (
                self.sandbox,
                limits,
                isolation.walls_signature(self.sandbox, hide=self._hide, keep_read=self._keep_read),
            )
            if ahead
            else None
        )
        # Started now so that its walls go up while pytest sets the cases up.
        self._spare: ChildProcess | None = None
        if prestart:
            self._spare = _take_ahead(self._signature) or self._new_child()

    def _new_child(self) -> ChildProcess:
        return ChildProcess(
            self.sandbox, hide=self._hide, limits=self._limits, keep_read=self._keep_read
        )

    # -- child lifecycle ---------------------------------------------------

    def _start(self) -> ChildProcess:
        while True:
            self._starts += 1
            if self._starts > len(self._cells) + 50:
                raise SubmissionError("crashed", "the notebook's process kept dying; gave up")
            child, self._spare = self._spare, None
            if child is None:
                child = self._new_child()
            try:
                wait = max(60.0, self._limits.timeout)
                child.ready(Deadline(wait, wait, end=self._end))
            except OutOfBudget:
                child.kill()
                raise SubmissionError("timeout", self._out_of_budget()) from None
            except (Dead, Timeout, Garbled, TooLarge):
                text = child.stderr_text() or child.exit_description()
                child.kill()
                raise SandboxError(f"the sandbox could not start: {text}") from None
            if not self.walls:
                self.walls, self.missing = tuple(child.walls), dict(child.missing)
            if self._run_cells(child):
                return child

    def _run_cells(self, child: ChildProcess) -> bool:
        """Run the cells in ``child``; False when one killed it (it is skipped next time)."""
        timeout = self._limits.timeout
        for cell in self._cells:
            if isinstance(cell, Bring):
                message: dict[str, Any] = {
                    "op": "bring",
                    "notebook": cell.notebook,
                    "names": list(cell.names),
                }
            elif (cell.notebook, cell.number) in self._skip:
                continue
            else:
                message = {"op": "cell", "number": cell.number, "source": cell.source}
                if cell.notebook is not None:
                    message["notebook"] = cell.notebook
            try:
                reply = child.request(message, self._deadline(child))
            except OutOfBudget:
                child.kill()
                raise SubmissionError("timeout", self._out_of_budget()) from None
            except Timeout as exc:
                child.kill()
                if isinstance(cell, Bring):
                    raise SandboxError(_bring_failed(cell)) from None
                limit = (
                    f"{self._limits.backstop:g} s of waiting" if exc.waited else f"{timeout:g} s"
                )
                self._skip_cell(cell, f"did not finish within {limit}")
                return False
            except (Dead, Garbled, TooLarge) as exc:
                if isinstance(cell, Bring):
                    child.kill()
                    raise SandboxError(_bring_failed(cell)) from None
                how = (
                    child.exit_description() if isinstance(exc, Dead) else "broke the grader's pipe"
                )
                child.kill()
                self._skip_cell(cell, f"ended the notebook's process (it {how})")
                return False
            if isinstance(cell, Bring):
                self._note_missing(cell, reply.get("missing"))
                continue
            error = reply.get("error")
            key = (cell.notebook, cell.number)
            if isinstance(error, dict) and key not in self._warned:
                self._warned.add(key)
                self.warnings.append(_cell_warning(cell, error))
        return True

    def _note_missing(self, bring: Bring, missing: Any) -> None:
        """Warn once per notebook of the functions it was run for but did not define."""
        if not isinstance(missing, list) or not missing or bring.notebook in self._brought_warned:
            return
        self._brought_warned.add(bring.notebook)
        names = ", ".join(str(m)[:60] for m in missing[:12])
        more = f" and {len(missing) - 12} more" if len(missing) > 12 else ""
        self.warnings.append(f"{bring.notebook} defines no {names}{more}")

    def _skip_cell(self, cell: Cell, why: str) -> None:
        key = (cell.notebook, cell.number)
        self._skip.add(key)
        self._warned.add(key)
        self.warnings.append(f"{cell.where} {why}; it was skipped and the notebook re-run")

    # -- calls -------------------------------------------------------------

    def _deadline(self, child: ChildProcess) -> Deadline:
        deadline = child.deadline()
        deadline.end = self._end
        return deadline

    def _out_of_budget(self) -> str:
        """The message of every call once the notebook's budget is spent (warned once)."""
        if self._budget_text is None:
            self._budget_text = (
                "the notebook used up its time budget; this and all later cases were not run"
            )
            self.warnings.append(self._budget_text)
        return self._budget_text

    def answer(self, call: Call) -> Any:
        if self._budget_text is not None or time.monotonic() >= self._end:
            self._drop_child()
            raise SubmissionError("timeout", self._out_of_budget())
        if self._timed_out is not None and self._timed_out[0] == call.question:
            raise SubmissionError("timeout", self._timed_out[1])
        message = _message(call)
        child = self._running_child()
        return self._unpack(self._request(child, message, call), call)

    def _running_child(self) -> ChildProcess:
        """The child to ask: the one alive, else a fresh one with the cells run."""
        if self.sandbox_error:
            raise SubmissionError("crashed", self.sandbox_error)
        if self._child is None or not self._child.alive():
            self._drop_child()
            try:
                self._child = self._start()
            except SandboxError as exc:
                self.sandbox_error = str(exc)
                raise SubmissionError("crashed", self.sandbox_error) from None
        return self._child

    def _request(self, child: ChildProcess, message: dict[str, Any], call: Call) -> dict[str, Any]:
        """The child's reply to one call; a child that fails on the way costs what it costs."""
        name = call.name
        try:
            return child.request(message, self._deadline(child))
        except OutOfBudget:
            self._drop_child()
            raise SubmissionError("timeout", self._out_of_budget()) from None
        except Timeout as exc:
            self._drop_child()
            text = (
                f"{name} timed out after {self._limits.backstop:g} s of waiting (not computing)"
                if exc.waited
                else f"{name} timed out after {self._limits.timeout:g} s"
            )
            self._timed_out = (call.question, text)
            self.warnings.append(f"question {call.question}: {text}; its other cases were not run")
            raise SubmissionError("timeout", text) from None
        except TooLarge:
            self._drop_child()
            raise SubmissionError(
                "unsupported",
                f"{name} returned an answer over {self._limits.max_reply >> 20} MiB",
            ) from None
        except (Dead, Garbled) as exc:
            how = child.exit_description() if isinstance(exc, Dead) else "broke the grader's pipe"
            self._drop_child()
            raise SubmissionError(
                "crashed", f"the notebook's process died while running {name} (it {how})"
            ) from None

    def _unpack(self, reply: dict[str, Any], call: Call) -> Any:
        """The answer in ``reply``, decoded; what the call printed is noted on ``call``."""
        printed = reply.pop("output", None)
        if isinstance(printed, str):
            # The child keeps ``printed`` characters and says how many it dropped; a child
            # whose learner code rewrote that is still held to it.
            call.output = printed[: self._limits.printed + 100]
        if len(reply) != 1 or not ("error" in reply or "ok" in reply):
            self._drop_child()
            raise SubmissionError(
                "crashed", f"the notebook's process sent a malformed reply to {call.name}"
            )
        if "error" in reply:
            raise SubmissionError.from_dict(reply["error"])
        try:
            return wire.decode(reply["ok"])
        except (wire.WireError, RecursionError, ValueError, TypeError) as exc:
            raise SubmissionError(
                "unsupported", f"{call.name} returned malformed data: {exc}"
            ) from None

    @property
    def uid(self) -> int | None:
        """The uid the current child runs as (None: no child, or none of its own)."""
        return self._child.uid if self._child is not None else None

    def stop_child(self) -> None:
        """Kill the current child; the next call starts a fresh one (cells re-run)."""
        self._drop_child()

    def _drop_child(self) -> None:
        if self._child is not None:
            self._child.kill()
            self._child = None

    def close(self) -> None:
        if self._signature is not None and self._child is not None:
            # A grading worker goes on to the next notebook while the kernel takes this
            # child down (the signals are sent now; see ChildProcess.kill).
            self._child.kill(wait=False)
            self._child = None
        self._drop_child()
        if self._spare is not None:
            self._spare.kill()
            self._spare = None
        if self._signature is not None:
            _put_ahead(self._signature, self._new_child())


# One child forked ahead for this process's next notebook: (signature, owner pid, child).
_AHEAD: list[tuple[Any, int, ChildProcess]] = []


def _take_ahead(signature: Any) -> ChildProcess | None:
    """The child forked ahead, if it was made with ``signature`` here and still runs."""
    while _AHEAD:
        made, owner, child = _AHEAD.pop()
        if owner != os.getpid():
            continue  # a copy of the process that made it: not ours
        if signature is not None and made == signature and child.alive():
            return child
        child.kill()
    return None


def _put_ahead(signature: Any, child: ChildProcess) -> None:
    _take_ahead(None)
    _AHEAD.append((signature, os.getpid(), child))


def drop_ahead() -> None:
    """Kill the child forked ahead for a next notebook, if any (a grading process's end)."""
    _take_ahead(None)


atexit.register(drop_ahead)
