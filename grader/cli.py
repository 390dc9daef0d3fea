"""The ``grader`` command line: one thin function per verb."""

from __future__ import annotations

import argparse
import math
import sys

from grader.grade import HIDDEN_CASES
from grader.isolation import DEFAULT_TIMEOUT


def _grade(args: argparse.Namespace) -> int:
    from grader.grade import InputError, main
    from grader.sandbox import SandboxError

    try:
        results = main(
            args.submissions,
            args.out,
            jobs=args.jobs,
            timeout=args.timeout,
            hidden=args.hidden_cases,
            budget=args.budget,
            force=args.force,
            sandbox=args.sandbox,
            secret_file=args.secret_file,
            name_from=args.name_from,
            roster=args.roster,
            lms=args.lms,
            scheduler=args.scheduler,
        )
    except (InputError, SandboxError) as exc:
        print(f"grader grade: error: {exc}", file=sys.stderr)
        return 2
    errors = sum(1 for r in results if r.error)
    print(
        f"graded {len(results)} notebook(s) into {args.out}/grades.csv"
        + (f"; {errors} with errors (see the error column)" if errors else ""),
        file=sys.stderr,
    )
    return 1 if args.strict and errors else 0


def _check(args: argparse.Namespace) -> int:
    from grader.check import main

    return main(args.notebook, timeout=args.timeout, secret_file=args.secret_file)


def _release(args: argparse.Namespace) -> int:
    from grader.release import ReleaseError, main

    try:
        written = main(args.solutions_dir, args.notebooks_dir, force=args.force)
    except ReleaseError as exc:
        print(f"grader release: error: {exc}", file=sys.stderr)
        return 1
    for path in written:
        print(f"wrote {path}")
    if not written:
        print(f"{args.notebooks_dir} is up to date")
    return 0


def _gradescope(args: argparse.Namespace) -> int:
    from grader.gradescope import main

    try:
        path = main(
            args.out, timeout=args.timeout, notebook=args.notebook, secret_file=args.secret_file
        )
    except ValueError as exc:
        print(f"grader gradescope: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    if args.secret_file is None:
        print(
            "grader gradescope: a new secret was drawn for the hidden cases; pass "
            "--secret-file FILE to draw the same hidden cases in every build",
            file=sys.stderr,
        )
    return 0


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("graphics-course")
    except PackageNotFoundError:
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="grader",
        description=(
            "Grade the course's notebooks against the reference in `graphics`. "
            "Learner code runs in an isolated child process (bubblewrap where available); "
            "the tests and comparisons run in the grader."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    verbs = parser.add_subparsers(dest="verb", metavar="VERB")

    grade = verbs.add_parser(
        "grade",
        help="grade notebooks into a gradebook and feedback pages",
        description=(
            "Grade notebooks (files, or folders searched recursively for *.ipynb). "
            "A notebook named like the course's (01_transformations_2d.ipynb) is named "
            "after its folder, the learner (subs/alice/01_transformations_2d.ipynb -> alice); "
            "any other file after itself, its notebook read from the metadata "
            '{"grader": {"notebook": "NN_name"}}. Writes DIR/grades.csv (submission, total, '
            "max, one column per question, notebook, error; one row per learner and notebook), "
            "DIR/<submission>.json (every case) and DIR/<submission>.html (feedback). "
            "Learner names may start with '-': put the options first and '--' before the "
            "submissions, as in: grader grade --out DIR -- subs/*"
        ),
    )
    grade.add_argument(
        "submissions",
        nargs="+",
        metavar="SUBMISSIONS",
        help="the class's folder (one folder or one notebook per learner), or notebooks",
    )
    grade.add_argument("--out", required=True, metavar="DIR", help="output directory")
    grade.add_argument(
        "--jobs", type=int, default=1, metavar="N", help="worker processes (default 1)"
    )
    grade.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT,
        metavar="S",
        help=f"seconds one notebook cell or one call may take (default {DEFAULT_TIMEOUT:g})",
    )
    grade.add_argument(
        "--hidden-cases",
        choices=HIDDEN_CASES,
        default="show",
        help=(
            "how the HTML feedback shows the cases check() does not: 'show' in full (default), "
            "'summary' as pass/fail only, so their inputs and answers do not leak to learners; "
            "the JSON always has every case"
        ),
    )
    grade.add_argument(
        "--budget",
        type=float,
        default=120.0,
        metavar="S",
        help=(
            "seconds one notebook may take in all: reading it, its cells, its calls and "
            "judging its answers (default 120)"
        ),
    )
    grade.add_argument("--force", action="store_true", help="replace a gradebook already in --out")
    grade.add_argument(
        "--sandbox",
        choices=("auto", "bubblewrap", "fallback", "none"),
        default=None,
        help=(
            "the wall around learner code: 'auto' (default, or $GRADER_SANDBOX): bubblewrap "
            "where it runs, else the fallback (as root: a uid of its own, Landlock, seccomp, "
            "cgroups); 'none' is a plain subprocess with rlimits only and must be asked for. "
            "grades.csv and every feedback page say which wall each notebook got"
        ),
    )
    grade.add_argument(
        "--secret-file",
        metavar="FILE",
        help=(
            "the instructor's secret that draws the hidden cases (default $GRADER_SECRET or "
            "$GRADER_SECRET_FILE); keep it outside the course and the submissions"
        ),
    )
    grade.add_argument(
        "--name-from",
        choices=("folder", "email", "name", "sid"),
        default="folder",
        help=(
            "what names a learner: their folder (default), or for Gradescope's export "
            "(submission_metadata.yml) the submitter's email (the default there), name or sid"
        ),
    )
    grade.add_argument(
        "--roster",
        metavar="CSV",
        help=(
            "a CSV with the columns learner and id: grades.csv gets an id column, and "
            "learners with no submission (or not on it) are listed"
        ),
    )
    grade.add_argument(
        "--lms",
        action="store_true",
        help="also write DIR/lms.csv: one row per learner (learner, id, total, max)",
    )
    grade.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help=(
            "grade on a Dask cluster (tcp://host:8786) instead of --jobs local workers; "
            "each worker needs bubblewrap and the course installed"
        ),
    )
    grade.add_argument(
        "--strict",
        action="store_true",
        help="exit with status 1 when any row has an error (for scripts and CI)",
    )
    grade.set_defaults(run=_grade)

    check = verbs.add_parser(
        "check",
        help="grade one notebook and print the result for its learner",
        description=(
            "Run one notebook's public cases (in the sandbox) and print a summary, as check() "
            "does in the notebook. The hidden cases are graded and shown only with the "
            "instructor's secret (--secret-file, or $GRADER_SECRET / $GRADER_SECRET_FILE)."
        ),
    )
    check.add_argument("notebook", metavar="NOTEBOOK", help="a .ipynb file")
    check.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT,
        metavar="S",
        help=f"per call (default {DEFAULT_TIMEOUT:g})",
    )
    check.add_argument(
        "--secret-file",
        default=None,
        metavar="FILE",
        help="the instructor's secret: also run and show every hidden case, drawn from it",
    )
    check.set_defaults(run=_check)

    release = verbs.add_parser(
        "release",
        help="make learner notebooks from the solution notebooks",
        description=(
            "Copy every notebook of SOLUTIONS_DIR into NOTEBOOKS_DIR with each region between "
            "'### BEGIN SOLUTION' and '### END SOLUTION' replaced by "
            "raise NotImplementedError(...), outputs cleared (except in cells whose first line "
            "is '# NBVAL_CHECK_OUTPUT', whose stored output nbval compares); byte-identical "
            "on re-runs. "
            "Refuses to write into SOLUTIONS_DIR (or a folder inside or around it), and to "
            "overwrite a learner notebook changed since its release, unless --force."
        ),
    )
    release.add_argument("solutions_dir", metavar="SOLUTIONS_DIR")
    release.add_argument("notebooks_dir", metavar="NOTEBOOKS_DIR")
    release.add_argument(
        "--force",
        action="store_true",
        help=(
            "overwrite learner notebooks even when they were changed after their release "
            "or hold solution markers (without it, such files stop the release, named)"
        ),
    )
    release.set_defaults(run=_release)

    gradescope = verbs.add_parser(
        "gradescope",
        help="build a Gradescope autograder zip",
        description=(
            "Write a Gradescope autograder: a zip with setup.sh (installs bubblewrap and a wheel "
            "of this installed course, then prints which sandbox works there), run_autograder "
            "(grades /autograder/submission/*.ipynb into /autograder/results/results.json, one "
            "test per question; questions with hidden cases, and the total, show once grades are "
            "published) and the secret the hidden cases are drawn from."
        ),
    )
    gradescope.add_argument(
        "--out", default="autograder.zip", metavar="ZIP", help="default autograder.zip"
    )
    gradescope.add_argument(
        "--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="S", help="per call"
    )
    gradescope.add_argument(
        "--notebook",
        default=None,
        metavar="NN_name",
        help="grade this notebook only (other uploaded notebooks are ignored, and said so)",
    )
    gradescope.add_argument(
        "--secret-file",
        default=None,
        metavar="FILE",
        help="the hidden cases' secret, kept outside the course (default: a new random one)",
    )
    gradescope.set_defaults(run=_gradescope)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return 0
    if getattr(args, "jobs", 1) < 1:
        parser.error(f"--jobs must be >= 1; got {args.jobs}")
    for option in ("timeout", "budget"):
        value = getattr(args, option, 1.0)
        if not (math.isfinite(value) and value > 0):
            parser.error(f"--{option} must be a number > 0; got {value}")
    try:
        return args.run(args)
    except KeyboardInterrupt:
        print("grader: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
