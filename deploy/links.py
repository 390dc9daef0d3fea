"""nbgitpuller links: one click pulls the course into a learner's server, keeping their work.

A link names the hub, the course's git repository and branch, the folder the
course goes to in the learner's home, and what to open afterwards. The first
click clones the course; later clicks merge the instructor's new commits into
the learner's copy, their own edits winning where both changed a file
(nbgitpuller's rule), and a file they deleted comes back.

    python deploy/links.py --hub https://hub.example.edu \\
        --repo https://git.example.edu/graphics-course.git notebooks/01_transformations_2d.ipynb

prints the link to put on the course page for that notebook (with no notebook:
the notebooks folder).
"""

from __future__ import annotations

import argparse
from urllib.parse import quote, urlencode

DEFAULT_FOLDER = "graphics-course"


def pull_path(
    repo: str, branch: str = "main", folder: str = DEFAULT_FOLDER, open_path: str = "notebooks"
) -> str:
    """The part of the link after the learner's server: ``git-pull?repo=...``.

    Parameters
    ----------
    repo : str
        The course's git URL (any URL ``git clone`` takes, a local path too).
    branch : str
        The branch to follow.
    folder : str
        The folder in the learner's home the course is pulled into.
    open_path : str
        The file or folder of the course to open in JupyterLab once pulled.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``repo``, ``branch`` or ``folder`` is empty, or ``folder`` is not a plain name.

    Examples
    --------
    >>> pull_path("https://example.org/c.git", open_path="notebooks/01_x.ipynb")
    'git-pull?repo=https%3A%2F%2Fexample.org%2Fc.git&branch=main&targetpath=graphics-course&urlpath=lab%2Ftree%2Fgraphics-course%2Fnotebooks%2F01_x.ipynb'
    """
    for name, value in (("repo", repo), ("branch", branch), ("folder", folder)):
        if not value:
            raise ValueError(f"{name} must not be empty; got {value!r}")
    if "/" in folder or folder in (".", ".."):
        raise ValueError(f"folder must be a plain folder name; got {folder!r}")
    urlpath = f"lab/tree/{quote(folder)}/{quote(open_path.strip('/'))}".rstrip("/")
    query = {"repo": repo, "branch": branch, "targetpath": folder, "urlpath": urlpath}
    return "git-pull?" + urlencode(query, quote_via=quote)


def link(
    hub: str,
    repo: str,
    branch: str = "main",
    folder: str = DEFAULT_FOLDER,
    open_path: str = "notebooks",
) -> str:
    """The whole link for the course page, through ``/hub/user-redirect/`` to fit every learner.

    Examples
    --------
    >>> link("https://hub.example.edu/", "https://example.org/c.git").split("?")[0]
    'https://hub.example.edu/hub/user-redirect/git-pull'
    """
    return f"{hub.rstrip('/')}/hub/user-redirect/{pull_path(repo, branch, folder, open_path)}"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Print nbgitpuller links for the course.")
    parser.add_argument("--hub", required=True, help="the hub's address, https://hub.example.edu")
    parser.add_argument("--repo", required=True, help="the course's git URL")
    parser.add_argument("--branch", default="main")
    parser.add_argument("--folder", default=DEFAULT_FOLDER, help="the folder in each home")
    parser.add_argument("paths", nargs="*", default=["notebooks"], help="what to open")
    args = parser.parse_args(argv)
    for path in args.paths:
        print(link(args.hub, args.repo, args.branch, args.folder, path))


if __name__ == "__main__":
    main()
