"""Hidden means hidden: secret-drawn inputs, public cases first, nothing learner-worded after.

The suites are run in process against the reference with a submission that
records every call's arguments, once per secret: the public cases must get
the same inputs whatever the secret (``check()`` shows them on the learner's
machine, where there is no secret), and every question must have hidden
inputs that change with it.
"""

from __future__ import annotations

import hashlib
from collections import defaultdict
from typing import Any

import numpy as np
import pytest

from grader import hidden
from grader.check import NamespaceSubmission
from grader.grade import grade_one
from grader.plugin import run_suite
from tests.grader.helpers import SUITES, TOY_CORRECT, write
from tests.grader.test_questions import NOTEBOOKS, reference_namespace


def _digest(value: Any, into: Any) -> None:
    if isinstance(value, np.ndarray):
        into.update(f"{value.dtype}{value.shape}".encode())
        into.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, list | tuple):
        into.update(f"{type(value).__name__}{len(value)}(".encode())
        for item in value:
            _digest(item, into)
        into.update(b")")
    elif isinstance(value, dict):
        into.update(b"{")
        for key in sorted(value):
            into.update(repr(key).encode())
            _digest(value[key], into)
        into.update(b"}")
    else:
        into.update(repr(value).encode())


class Recording(NamespaceSubmission):
    """The reference's namespace, noting a digest of every call's arguments per case."""

    def __init__(self, namespace):
        super().__init__(namespace)
        self.seen: dict[str, list[str]] = defaultdict(list)

    def answer(self, call):
        digest = hashlib.sha256()
        _digest([call.name, list(call.args), call.kwargs], digest)
        self.seen[f"{call.question}/{call.case}"].append(digest.hexdigest())
        return super().answer(call)


def _inputs(notebook: str, monkeypatch, secret: str | None):
    if secret is None:
        monkeypatch.delenv(hidden.SECRET_ENV, raising=False)
    else:
        monkeypatch.setenv(hidden.SECRET_ENV, secret)
    monkeypatch.delenv(hidden.SECRET_FILE_ENV, raising=False)
    submission = Recording(reference_namespace(notebook))
    result = run_suite(notebook, submission)
    assert result.error is None and result.total == pytest.approx(result.max), [
        (c.case, c.message) for c in result.cases if not c.passed
    ]
    public = {f"{c.question}/{c.case}" for c in result.cases if c.public}
    return submission.seen, public, result


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_hidden_inputs_come_from_the_secret_and_public_ones_do_not(notebook, monkeypatch):
    first, public, result = _inputs(notebook, monkeypatch, "first secret")
    second, _, _ = _inputs(notebook, monkeypatch, "second secret")
    assert set(first) == set(second)
    for case in public:
        assert first[case] == second[case], f"public case {case} depends on the secret"
    changed = {
        case.split("/")[0] for case in first if case not in public and first[case] != second[case]
    }
    # bayer_matrix's only input is a small power of two: there is nothing to draw.
    questions = {q.question for q in result.questions} - {"bayer_matrix"}
    assert sorted(questions - changed) == [], "these questions' hidden inputs ignore the secret"


def test_without_a_secret_hidden_inputs_are_the_development_ones(monkeypatch):
    monkeypatch.delenv(hidden.SECRET_ENV, raising=False)
    monkeypatch.delenv(hidden.SECRET_FILE_ENV, raising=False)
    assert hidden.mode() == "development"
    development = hidden.rng("01_transformations_2d", 0).normal(size=3)
    assert np.array_equal(development, hidden.rng("01_transformations_2d", 0).normal(size=3))
    monkeypatch.setenv(hidden.SECRET_ENV, "s3cret")
    assert hidden.mode() == "secret"
    assert not np.array_equal(development, hidden.rng("01_transformations_2d", 0).normal(size=3))


def test_the_secret_can_come_from_a_file(monkeypatch, tmp_path):
    monkeypatch.delenv(hidden.SECRET_ENV, raising=False)
    path = tmp_path / "secret"
    path.write_text("from a file\n")
    monkeypatch.setenv(hidden.SECRET_FILE_ENV, str(path))
    assert hidden.secret() == "from a file"
    monkeypatch.setenv(hidden.SECRET_ENV, "from a file")
    from_env = hidden.seed("x", 1)
    monkeypatch.delenv(hidden.SECRET_ENV)
    assert hidden.seed("x", 1) == from_env


def test_an_empty_or_missing_secret_file_is_an_error(monkeypatch, tmp_path):
    monkeypatch.delenv(hidden.SECRET_ENV, raising=False)
    (tmp_path / "empty").write_text("  \n")
    monkeypatch.setenv(hidden.SECRET_FILE_ENV, str(tmp_path / "empty"))
    with pytest.raises(ValueError, match="secret file must hold a secret; .*empty is empty"):
        hidden.secret()
    monkeypatch.setenv(hidden.SECRET_FILE_ENV, str(tmp_path / "absent"))
    with pytest.raises(ValueError, match="secret file must be a readable text file; got .*absent"):
        hidden.secret()


def test_seed_rejects_bad_names():
    with pytest.raises(ValueError, match="suite must be a notebook name; got ''"):
        hidden.seed("", 1)
    with pytest.raises(ValueError, match="key must be an int or a str; got 1.5"):
        hidden.seed("x", 1.5)


# A learner whose `double` notes every argument it gets, and whose `identity` (graded
# after `double` in the toy suite) raises that log, and prints it.
SPY = (
    TOY_CORRECT
    + """
SEEN = []
_double = double

def double(x):
    SEEN.append(x)
    return _double(x)

def identity(n):
    print("seen so far:", SEEN)
    raise ValueError(f"seen so far: {SEEN}")
"""
)


@pytest.mark.slow
def test_no_public_case_shows_what_a_learner_saw_in_a_hidden_one(tmp_path):
    path = write(tmp_path / "90_toy.ipynb", SPY)
    result = grade_one(path, suites_dir=str(SUITES), timeout=5)
    assert result.error is None, result.error
    public_identity = [c for c in result.question("identity").cases if c.public]
    assert public_identity and not public_identity[0].passed
    shown = public_identity[0].message + (public_identity[0].output or "")
    assert "seen so far: [1.0, -2.5]" in shown
    assert "3.0" not in shown and "1000000.0" not in shown
    # The results keep the suite's order: public and hidden cases of `double` as written.
    assert [c.case for c in result.question("double").cases] == [
        "test_double[1.0]",
        "test_double[-2.5]",
        "test_double[3.0]",
        "test_double[1000000.0]",
    ]


class Warner(NamespaceSubmission):
    """A submission whose calls leave warnings worded by the learner's arguments."""

    def answer(self, call):
        self.warnings.append(f"cell 2, line 1 raised ValueError: called with {call.args}")
        self.warnings.append(
            f"question {call.name}: {call.name} timed out after 2 s; its other cases were not run"
        )
        return super().answer(call)


def test_warnings_worded_after_hidden_cases_began_are_withheld():
    import tests.grader.toy_reference as ref

    result = run_suite("90_toy", Warner(vars(ref)), suites_dir=SUITES, questions=["double"])
    texts = result.warnings
    assert "cell 2, line 1 raised ValueError: called with (1.0,)" in texts
    assert "cell 2, line 1 raised ValueError: called with (-2.5,)" in texts
    assert not any("3.0" in w or "1000000.0" in w for w in texts), texts
    assert (
        texts.count("cell 2, line 1: an error after hidden cases began (its text is withheld)") == 2
    )
    assert (
        texts.count("question double: double timed out after 2 s; its other cases were not run")
        == 4
    )
