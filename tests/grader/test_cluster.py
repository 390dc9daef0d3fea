"""grader.cluster: the same batch on a local Dask cluster of two worker processes."""

from __future__ import annotations

import os
import textwrap
import time

import distributed
import pytest

from grader import cluster, hidden
from grader.cluster import ClusterError, grade_on_cluster
from grader.grade import Settings, grade_all, plan, write_reports
from tests.grader.helpers import SUITES, TOY_CORRECT, write

pytestmark = pytest.mark.slow


def _comparable(result):
    data = result.to_dict()
    data.pop("seconds", None)
    return data


@pytest.fixture(scope="module")
def client():
    """Two worker processes of one thread each, as an instructor would start them."""
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as local,
        distributed.Client(local, set_as_default=False) as connected,
    ):
        yield connected


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    root = tmp_path_factory.mktemp("class")
    subs = root / "subs"
    write(subs / "alice" / "90_toy.ipynb", TOY_CORRECT)
    write(subs / "alice" / "91_extra.ipynb", "def triple(x):\n    return 3 * x")
    write(
        subs / "bob" / "90_toy.ipynb",
        TOY_CORRECT.replace("np.linspace(0.0, 1.0, n)", "np.linspace(1.0, 0.0, n)"),
    )
    write(subs / "carol" / "90_toy.ipynb", "def double(x):\n    raise RuntimeError('no')")
    write(subs / "dave" / "90_toy.ipynb", "import os\nos._exit(3)")
    (subs / "zed").mkdir()
    (subs / "zed" / "90_toy.ipynb").write_text("{broken")
    write(subs / "erin" / "55_unknown.ipynb", "x = 1")
    return root


def test_the_cluster_gives_the_rows_and_files_of_the_local_pool(client, klass, tmp_path):
    jobs = plan([klass / "subs"], str(SUITES))
    settings = Settings(suites_dir=str(SUITES))
    local = grade_all(jobs, settings, jobs_count=1, progress=False)
    seen = []
    with distributed.get_task_stream(client) as stream:
        remote = grade_on_cluster(
            jobs, settings, client, on_result=lambda i, r: seen.append((i, r)), progress=False
        )
    assert [_comparable(r) for r in remote] == [_comparable(r) for r in local]
    assert sorted(i for i, _ in seen) == list(range(len(jobs)))
    assert all(remote[i] is r for i, r in seen)
    # Both worker processes took a share of the class.
    assert len({task["worker"] for task in stream.data}) == 2
    by_name = {(r.submission, r.notebook): r for r in remote}
    assert by_name["alice", "90_toy"].total == 6 and by_name["bob", "90_toy"].total == 5
    assert "not a Jupyter notebook" in by_name["zed", "90_toy"].error
    assert by_name["alice", "90_toy"].sandbox in ("bubblewrap", "fallback")
    assert by_name["alice", "90_toy"].path == str(klass / "subs" / "alice" / "90_toy.ipynb")
    write_reports(local, tmp_path / "local")
    write_reports(remote, tmp_path / "remote")
    names = sorted(p.name for p in (tmp_path / "local").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "remote").iterdir())
    assert "grades.csv" in names and "alice.html" in names
    for name in names:
        if not name.endswith(".json"):  # the JSON holds the seconds each notebook took
            assert (tmp_path / "remote" / name).read_bytes() == (
                tmp_path / "local" / name
            ).read_bytes(), name


SECRET_SUITE = '''
    """A notebook ``93_secret`` whose hidden case is drawn from the instructor's secret."""

    from grader import hidden
    from grader.plugin import question

    NOTEBOOK = "93_secret"
    REFERENCE_MODULES = ()


    @question("coin", points=1)
    def test_coin(submission):
        assert submission.coin() == int(hidden.rng(NOTEBOOK, 0).integers(0, 2)), "wrong side"
'''


def _coin(secret):
    old = {name: os.environ.pop(name, None) for name in (hidden.SECRET_ENV, hidden.SECRET_FILE_ENV)}
    try:
        os.environ[hidden.SECRET_ENV] = secret
        return int(hidden.rng("93_secret", 0).integers(0, 2))
    finally:
        for name, value in old.items():
            os.environ.pop(name, None)
            if value is not None:
                os.environ[name] = value


def test_the_instructors_secret_decides_the_hidden_cases_not_the_workers(client, tmp_path):
    suites = tmp_path / "suites"
    suites.mkdir()
    (suites / "q93_secret.py").write_text(textwrap.dedent(SECRET_SUITE))
    workers_secret = "the workers' own secret"
    # A secret whose coin lands on the other side from the workers' own one.
    secret = next(
        f"secret {n}" for n in range(100) if _coin(f"secret {n}") != _coin(workers_secret)
    )
    (tmp_path / "secret").write_text(secret)
    write(tmp_path / "subs" / "ann" / "93_secret.ipynb", f"def coin():\n    return {_coin(secret)}")
    jobs = plan([tmp_path / "subs"], str(suites))
    settings = Settings(suites_dir=str(suites), secret_file=str(tmp_path / "secret"))
    client.run(os.environ.__setitem__, hidden.SECRET_ENV, workers_secret)
    try:
        [remote] = grade_on_cluster(jobs, settings, client, progress=False)
    finally:
        client.run(os.environ.pop, hidden.SECRET_ENV, None)
    [local] = grade_all(jobs, settings, progress=False)
    assert remote.total == local.total == 1
    assert _comparable(remote) == _comparable(local)


STUCK_SUITE = '''
    """A notebook ``94_stuck`` whose judge itself hangs (a grader bug, not the learner's)."""

    import time

    from grader.plugin import question

    NOTEBOOK = "94_stuck"
    REFERENCE_MODULES = ()


    @question("anything", points=1)
    def test_anything(submission):
        if submission.anything() == "hang":
            time.sleep(600)
'''


def test_a_notebook_stuck_in_the_grader_costs_its_row_and_the_worker_is_replaced(client, tmp_path):
    suites = tmp_path / "suites"
    suites.mkdir()
    (suites / "q94_stuck.py").write_text(textwrap.dedent(STUCK_SUITE))
    write(tmp_path / "subs" / "a" / "94_stuck.ipynb", "def anything():\n    return 'hang'")
    for learner in "bcd":
        write(tmp_path / "subs" / learner / "94_stuck.ipynb", "def anything():\n    return 1")
    jobs = plan([tmp_path / "subs"], str(suites))
    settings = Settings(suites_dir=str(suites), budget=3.0, grace=1.0)
    started = time.monotonic()
    results = grade_on_cluster(jobs, settings, client, progress=False)
    assert time.monotonic() - started < 60
    assert results[0].error == (
        "grading took longer than the notebook's budget of 3 s (in the grader itself: "
        "reading the notebook or judging its answers); not graded"
    )
    assert [(r.total, r.error) for r in results[1:]] == [(1, None)] * 3
    # Both workers are there again and grade.
    client.wait_for_workers(2, timeout=60)
    again = grade_on_cluster(jobs[1:], settings, client, progress=False)
    assert [r.total for r in again] == [1, 1, 1]


def test_a_worker_with_another_version_of_the_course_is_refused(client, klass):
    jobs = plan([klass / "subs"], str(SUITES))
    one = sorted(client.scheduler_info()["workers"])[0]

    def other_version():
        import grader.cluster

        grader.cluster.real_fingerprint = grader.cluster.course_fingerprint
        grader.cluster.course_fingerprint = lambda suites_dir=None: "0" * 64

    def same_version():
        import grader.cluster

        grader.cluster.course_fingerprint = grader.cluster.real_fingerprint

    client.run(other_version, workers=[one])
    try:
        with pytest.raises(ClusterError, match=f"{one} .*has another version of the course"):
            grade_on_cluster(jobs, Settings(suites_dir=str(SUITES)), client, progress=False)
    finally:
        client.run(same_version, workers=[one])
    assert len(grade_on_cluster(jobs[:1], Settings(suites_dir=str(SUITES)), client)) == 1


def test_no_scheduler_at_the_address_is_a_plain_error(monkeypatch, klass):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 1.0)
    with pytest.raises(ClusterError, match="no Dask scheduler answered at tcp://127.0.0.1:9 "):
        grade_on_cluster([], Settings(), "tcp://127.0.0.1:9", progress=False)


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("", "address must be a scheduler address such as tcp://host:8786; got ''"),
        (8786, r"address must be a scheduler address \(tcp://host:8786\).*; got int"),
    ],
)
def test_a_bad_address_is_refused(address, message):
    with pytest.raises(ValueError, match=message):
        grade_on_cluster([], Settings(), address, progress=False)


def test_the_fingerprint_follows_the_suites(tmp_path):
    (tmp_path / "q1.py").write_text("x = 1\n")
    before = cluster.course_fingerprint(str(tmp_path))
    assert cluster.course_fingerprint(str(tmp_path)) == before
    (tmp_path / "q1.py").write_text("x = 22\n")
    assert cluster.course_fingerprint(str(tmp_path)) != before
    assert cluster.course_fingerprint() != before


def test_grade_with_a_scheduler_writes_the_files_of_the_local_pool(client, klass, tmp_path):
    import json
    import re

    from grader.grade import main

    def comparable(path):
        data = path.read_bytes()
        if path.name == "class.json":
            report = json.loads(data)
            report.pop("seconds")
            return json.dumps(report).encode()
        if path.name == "class.html":
            return re.sub(rb"<h2>Grading time</h2>.*?</table>", b"", data, flags=re.S)
        return data

    options = {"suites_dir": str(SUITES), "progress": False}
    main([klass / "subs"], tmp_path / "local", jobs=1, **options)
    main([klass / "subs"], tmp_path / "cluster", scheduler=client.scheduler.address, **options)
    names = sorted(p.name for p in (tmp_path / "local").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "cluster").iterdir())
    assert "grades.csv" in names and "class.html" in names
    for name in names:
        assert comparable(tmp_path / "local" / name) == comparable(tmp_path / "cluster" / name), (
            name
        )


def test_the_command_line_offers_the_scheduler(capsys):
    from grader.cli import main as cli

    with pytest.raises(SystemExit):
        cli(["grade", "--help"])
    assert "--scheduler ADDRESS" in capsys.readouterr().out
