"""grasp_harness: the task-dependent grasp metric ``eta`` from Python.

The same library as the ``harness`` command line tool, called in-process:

* ``solve(problem)``: one instantaneous problem (a problem file's path, its
  TOML or JSON text, or a dict of the same fields) -> ``Solution``, as
  ``harness solve FILE`` solves it.
* ``Scenario.load(path)`` / ``Scenario.from_text(text)``: a scenario file;
  ``.cases``, ``.parameters``, ``.evaluate(simulate=False, jobs=None)``: per
  case numpy arrays of ``s``, ``eta``, status codes, ``argmin``, ``eta*``,
  the wrenches at every pose, and with ``simulate=True`` the verdicts, as
  ``harness run`` computes them.
* ``plan(scenario, candidates=None, ...)``: where to grasp, ranked as
  ``harness plan`` ranks it, as arrays (``PlanResult.dataframe()`` with
  pandas, when it is installed).
* ``solve_batch(template, positions=..., ...)``: many problems of one
  structure from numpy arrays, on every core with the GIL released.

Bad input raises ``InputError`` (a ``ValueError``) with the CLI's message and
``file``, ``line``, ``column``, ``field``; a bug raises ``InternalError``.
Status codes index ``STATUS_NAMES``.
"""

from ._errors import InputError, InternalError
from ._native import (
    PLAN_STATUS_NAMES,
    STATUS_NAMES,
    BatchResult,
    Case,
    CaseEvaluation,
    Evaluation,
    PlanResult,
    Scenario,
    Solution,
    __version__,
    batch_arrays,
    batch_fields,
    plan,
    problem_toml,
    solve,
    solve_batch,
)

__all__ = [
    "BatchResult",
    "Case",
    "CaseEvaluation",
    "Evaluation",
    "InputError",
    "InternalError",
    "PLAN_STATUS_NAMES",
    "PlanResult",
    "STATUS_NAMES",
    "Scenario",
    "Solution",
    "__version__",
    "batch_arrays",
    "batch_fields",
    "plan",
    "problem_toml",
    "solve",
    "solve_batch",
]

