"""The question suites: one pytest module per notebook, ``qNN_<notebook>.py``.

Each module names its notebook (``NOTEBOOK``) and the reference modules its
expected values come from (``REFERENCE_MODULES``); each graded function is a
question (``@question(name, points)``) with public cases (shown by ``check``
in the notebook) and hidden ones (edge cases, seeded random cases), compared
with the reference by :mod:`grader.compare`. Question names are the graded
functions' names, unique across the course: they are the gradebook's columns.

Tolerances, stated once here and used by every suite unless it says why not:

- ``ATOL`` = 1e-9 (with ``RTOL`` = 1e-9 where values can be large): matrices,
  vectors and coordinates computed in float64 by a few arithmetic steps, so a
  correct answer differs from the reference by rounding only (about 1e-15),
  while a wrong formula differs by far more;
- ``COLOR_ATOL`` = 1e-6: colours and intensities, where powers, logarithms
  and hue arithmetic may be written in several equivalent ways.

Rasterization is compared exactly (integer pixels), triangulations by
validity, dithered images exactly, other images within ``COLOR_ATOL``.
"""

from __future__ import annotations

ATOL = 1e-9
RTOL = 1e-9
COLOR_ATOL = 1e-6
