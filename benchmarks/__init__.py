"""Side-by-side benchmarks of the reference against its anchor libraries.

Run them all with ``make bench`` (``python -m benchmarks``), or some with
``python -m benchmarks polygons picking``. Each ``bench_<topic>.py`` module
defines ``run(table)`` and adds rows to the table; benchmarks report, they
never fail the build.
"""
