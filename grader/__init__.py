"""The course's auto-grader: question suites, an isolated judge, and the CLI."""

from grader.check import check

__all__ = ["check"]
