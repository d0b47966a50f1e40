"""Type stubs of grasp_harness (the Rust extension grasp_harness._native and its wrappers)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._errors import InputError as InputError
from ._errors import InternalError as InternalError

__version__: str

#: Status names, indexed by the status codes of every status array:
#: ("optimal", "infeasible", "unbounded", "solver_failure", "blocked", "unreachable").
STATUS_NAMES: List[str]
#: The planner's status names (the above, then "off_surface", "bad_placement"),
#: indexed by ``PlanResult.candidates()["status"]``.
PLAN_STATUS_NAMES: List[str]

#: A problem: a problem file's path, its TOML or JSON text, or a dict of the same fields.
Problem = Union[str, "os.PathLike[str]", Mapping[str, Any]]
#: A float64 array (or a list of numbers) for ``solve_batch``.
FloatArray = Union[npt.NDArray[np.float64], Sequence[Any], float]

class Solution:
    """One solve, as ``harness solve FILE --json`` prints it."""

    @property
    def status(self) -> str:
        """``optimal``, ``infeasible``, ``unbounded``, ``solver_failure``, ``blocked`` or ``unreachable``."""
    @property
    def status_code(self) -> int:
        """The index of ``status`` in ``STATUS_NAMES``."""
    @property
    def eta(self) -> Optional[float]:
        """``eta`` (N for a finite pitch, N·m for a pure moment); ``None`` unless optimal."""
    @property
    def fingers(self) -> List[str]: ...
    @property
    def environment(self) -> List[str]: ...
    @property
    def contacts(self) -> List[str]:
        """The fingers, then the environment contacts: the rows of the wrench arrays."""
    @property
    def wrenches_contact(self) -> npt.NDArray[np.float64]:
        """``(C, 6)``: ``[f_t, f_o, f_n, m_t, m_o, m_n]`` of each contact in its own frame; NaN unless optimal."""
    @property
    def wrenches_body(self) -> npt.NDArray[np.float64]:
        """``(C, 6)``: ``[f; tau]`` of each contact in ``{b}`` (moment about its origin); NaN unless optimal."""
    @property
    def joint_torques(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Per manipulator (by finger): ``J^T f_c + g``, N·m."""
    @property
    def modes(self) -> Dict[str, str]:
        """Each environment contact's mode (``fixed`` supports left out)."""
    @property
    def iterations(self) -> int: ...
    @property
    def solver(self) -> str:
        """``dense_ipm``, ``clarabel`` or ``none``."""
    @property
    def solve_us(self) -> float: ...
    @property
    def details(self) -> Dict[str, Any]:
        """The status with its details (``supports``, ``contacts``, ``solver_status``, ...)."""
    def to_json(self) -> str:
        """The JSON ``harness solve FILE --json`` prints."""

def solve(problem: Problem) -> Solution:
    """Solves one instantaneous problem as ``harness solve`` does.

    ``problem``: an ``os.PathLike`` or a string path (TOML, or JSON for
    ``.json``), a string of TOML or JSON text (one with a newline, ``=`` or a
    leading ``{``), or a dict of the problem file's fields (numbers, lists,
    numpy arrays). Raises ``InputError`` naming the file (``<dict>``,
    ``<text>``), line, column and field of bad input.
    """

def problem_toml(problem: Problem) -> str:
    """The problem as the TOML problem file ``harness run --dump-problems`` writes."""

class Case:
    """One case of a scenario: one value of every swept parameter and one task."""

    id: str
    index: int
    params: Dict[str, float]
    task: str
    poses: int

class CaseEvaluation:
    """One case along its motion (``P`` poses, ``C`` contacts)."""

    @property
    def id(self) -> str: ...
    @property
    def params(self) -> Dict[str, float]: ...
    @property
    def task(self) -> str: ...
    @property
    def s(self) -> npt.NDArray[np.float64]:
        """``(P,)``: the motion coordinate, rad or m, cumulative."""
    @property
    def eta(self) -> npt.NDArray[np.float64]:
        """``(P,)``: ``eta`` per pose, NaN where not optimal."""
    @property
    def status(self) -> npt.NDArray[np.uint8]:
        """``(P,)``: status codes (indices into ``STATUS_NAMES``)."""
    @property
    def iterations(self) -> npt.NDArray[np.uint32]: ...
    @property
    def eta_star(self) -> Optional[float]:
        """``eta* = min eta`` over the motion; ``None`` unless every pose is optimal."""
    @property
    def global_status(self) -> str: ...
    @property
    def argmin(self) -> Optional[int]:
        """The pose of ``eta*``."""
    @property
    def first_not_optimal(self) -> Optional[int]: ...
    @property
    def zero_crossing_s(self) -> Optional[float]: ...
    @property
    def contacts(self) -> List[str]:
        """The contacts of the first pose (fingers, then environment): the ``C`` axis."""
    def wrenches_contact(self) -> npt.NDArray[np.float64]:
        """``(P, C, 6)``: each contact's wrench in its own frame at each pose, NaN where not optimal."""
    def wrenches_body(self) -> npt.NDArray[np.float64]:
        """``(P, C, 6)``: each contact's wrench in ``{b}`` at each pose, NaN where not optimal."""
    @property
    def verdict(self) -> str:
        """The simulation check: ``passed``, ``failed``, ``as_documented`` or ``not_run``."""
    @property
    def simulation(self) -> Dict[str, Any]:
        """The simulation check as ``results.json`` has it: ``status`` and ``details`` (every check, its figures)."""
    def report(self) -> Dict[str, Any]:
        """The case exactly as ``results.json`` holds it."""
    def problems(self) -> List[str]:
        """Each pose's problem as a TOML problem file (``harness run --dump-problems``)."""

class Evaluation(Sequence[CaseEvaluation]):
    """The evaluated cases of a scenario, in ``results.json``'s order."""

    def __len__(self) -> int: ...
    def __getitem__(self, key: Union[int, str]) -> CaseEvaluation:  # type: ignore[override]
        """A case by position or by id (``"x_c=0.05/turn"``)."""
    @property
    def ids(self) -> List[str]: ...
    def results_json(self) -> str:
        """``results.json`` of these cases as ``harness run`` writes it (recording disabled)."""

class Scenario:
    """A scenario file, read and checked as ``harness run`` reads it."""

    @staticmethod
    def load(path: Union[str, "os.PathLike[str]"]) -> "Scenario": ...
    @staticmethod
    def from_text(text: str, path: Optional[Union[str, "os.PathLike[str]"]] = None) -> "Scenario":
        """``path`` names it in errors and anchors relative asset paths (default ``scenario.toml``)."""
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> str: ...
    @property
    def description(self) -> Optional[str]: ...
    @property
    def cases(self) -> List[Case]: ...
    @property
    def parameters(self) -> Dict[str, npt.NDArray[np.float64]]:
        """The swept parameters and their values (constants are not listed)."""
    def evaluate(self, simulate: bool = False, jobs: Optional[int] = None) -> Evaluation:
        """Every case along its motion (the CLI's case loop); ``simulate=True``
        adds the simulation check; ``jobs`` threads (default: every core)."""

class PlanResult:
    """Where to grasp: every candidate's row and the ranking of each task."""

    @property
    def tasks(self) -> List[str]: ...
    @property
    def fingers(self) -> List[str]: ...
    @property
    def variant(self) -> str: ...
    @property
    def note(self) -> Optional[str]: ...
    @property
    def status_names(self) -> List[str]: ...
    @property
    def counts(self) -> Dict[str, Dict[str, int]]: ...
    def candidates(self) -> Dict[str, Any]:
        """``id`` (N), ``eta``/``status``/``argmin``/``argmin_s`` (N, T), ``contact_points``/``normals`` (N, F, 3), ``message`` (N)."""
    def ranking(self, task: Optional[str] = None) -> Dict[str, Any]:
        """The best ``top`` of a task, best first: ``rank``, ``id``, ``index``, ``eta``, ``argmin``, ``argmin_s``, ``contact_points``, ``normals``."""
    def refined(self, task: Optional[str] = None) -> Dict[str, Any]:
        """With ``refine=True``: the refined best, with ``from``, ``eta_sample``, ``gain``, ``evaluations``."""
    def dataframe(self, task: Optional[str] = None, table: str = "ranking") -> Any:
        """A table (``ranking``, ``refined`` or ``candidates``) as a pandas DataFrame (needs pandas)."""
    def __len__(self) -> int: ...

def plan(
    scenario: Union[Scenario, str, "os.PathLike[str]"],
    candidates: Optional[Union[str, "os.PathLike[str]", Sequence[Mapping[str, Any]]]] = None,
    *,
    variant: Optional[Union[str, int]] = None,
    top: int = 10,
    refine: bool = False,
    jobs: Optional[int] = None,
) -> PlanResult:
    """Ranks finger placements by ``eta*`` over the whole motion, per task, as ``harness plan`` does.

    ``candidates``: a candidates file, a list of the file's objects
    (``{"id": ..., "fingers": {"c1": {"at": [...], "approach": [...]}}}``), or
    ``None`` to sample the scenario's ``[plan]`` table. ``variant``: the
    swept parameters' label (``"x_c=0.2"``) or index, needed when the
    scenario sweeps. ``refine``: the compass search of ``harness plan --refine``.
    """

class BatchResult:
    """What ``solve_batch`` returns (``B`` problems, ``C`` contacts)."""

    eta: npt.NDArray[np.float64]
    """``(B,)``: ``eta`` per problem, NaN unless optimal."""
    status: npt.NDArray[np.uint8]
    """``(B,)``: status codes (indices into ``STATUS_NAMES``)."""
    iterations: npt.NDArray[np.uint32]
    wrenches: Optional[npt.NDArray[np.float64]]
    """``(B, C, 6)`` with ``wrenches=True``: each contact's wrench in its own frame."""
    contacts: List[str]
    def __len__(self) -> int: ...

def solve_batch(
    template: Problem,
    *,
    jobs: Optional[int] = None,
    wrenches: bool = False,
    positions: Optional[FloatArray] = None,
    normals: Optional[FloatArray] = None,
    tangents: Optional[FloatArray] = None,
    mu: Optional[FloatArray] = None,
    e: Optional[FloatArray] = None,
    fn_min: Optional[FloatArray] = None,
    fn_max: Optional[FloatArray] = None,
    fixed: Optional[FloatArray] = None,
    task_direction: Optional[FloatArray] = None,
    task_point: Optional[FloatArray] = None,
    task_pitch: Optional[FloatArray] = None,
    external: Optional[FloatArray] = None,
) -> BatchResult:
    """Solves ``B`` problems of the template's structure on every core (the GIL released).

    The template (any form ``solve`` takes) gives the contacts, their models,
    names and modes, the manipulators; each array replaces one kind of number
    of every problem, contacts indexed fingers first, then environment
    (``C``). Each array has its per-problem shape (shared by every problem)
    or a leading ``B``: ``positions``, ``normals``, ``tangents`` ``(C, 3)``;
    ``mu``, ``fn_min`` (``-inf``: none), ``fn_max`` (``inf``: none) ``(C,)``;
    ``e`` ``(C, 3)``; ``fixed`` ``(C, 6)`` (the held values of ``fixed``
    supports; other entries are not read); ``task_direction``, ``task_point``
    ``(3,)``; ``task_pitch`` ``()`` (``inf``: a pure moment); ``external``
    ``(6,)``, ``[f; tau]`` in ``{b}``. Arrays must be float64. Each problem
    is solved as ``solve`` solves the same numbers (the same bits). Bad
    input raises ``InputError`` naming the array and index.
    """

def batch_arrays(problems: Sequence[Problem]) -> Tuple[str, Dict[str, npt.NDArray[np.float64]]]:
    """``(template, arrays)`` of problems of one structure, for ``solve_batch(template, **arrays)``."""

def batch_fields() -> List[str]:
    """The names of the arrays ``solve_batch`` reads."""
