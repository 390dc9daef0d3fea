"""The course's auto-grader: question suites, an isolated judge, and the CLI."""
