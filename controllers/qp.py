"""The fast solve path of the controllers' QPs (31) and (33): Clarabel called directly on the
data cvxpy compiles once from the same DPP problem.

A problem in disciplined parametrised programming (DPP) form compiles to Clarabel's

    minimise  x'P x / 2 + q'x + d   subject to   A x + s = b,  s in K,

where ``P, q, d, A, b`` are affine in the parameter values ``theta`` and the sparsity of ``P``
and ``A`` does not depend on them (cvxpy builds them as a fixed tensor times ``theta``).
:class:`DirectQP` reads that affine map from cvxpy once, column by column: the data at
``theta = 0`` and at each unit vector, obtained from ``Problem.get_problem_data`` (the same
call with which ``Problem.solve`` compiles), checked against cvxpy's own data at a random
``theta`` and at the construction's parameter values, and kept for later problems of the
same structure. Each solve then costs one matrix-vector product, an in-place data update of
one Clarabel solver, and Clarabel's iterations.

The solver is built once, like cvxpy's cached solver: on cvxpy's data at the parameter
values set at construction, which cvxpy's first solve would see. cvxpy then updates all of
``P, q, A, b`` in place at every solve, and Clarabel rescales updated data with the
equilibration of the first; :class:`DirectQP` updates everything once, then only the blocks
that vary, which leaves the solver with the same data. Settings, statuses and the
solution-present rule are cvxpy's: the same problem solved both ways gives the same status
and the same bits.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import clarabel
import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from cvxpy import settings as cvxpy_settings
from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import (
    CLARABEL,
    dims_to_solver_cones,
)

#: The two solve paths: ``"direct"`` (:class:`DirectQP`, the default) and ``"cvxpy"``
#: (``Problem.solve``, the reference).
QP_PATHS = ("direct", "cvxpy")
_PATH: contextvars.ContextVar[str] = contextvars.ContextVar("qp_path", default="direct")


def check_qp_path(path: str) -> str:
    """``path`` if it is one of :data:`QP_PATHS`, else ``ValueError``."""
    if path not in QP_PATHS:
        raise ValueError(f"unknown QP path {path!r}, expected one of {QP_PATHS}")
    return path


def default_qp_path() -> str:
    """The path a controller uses when it is not given one (``"direct"`` unless
    :func:`qp_path` says otherwise)."""
    return _PATH.get()


@contextlib.contextmanager
def qp_path(path: str) -> Iterator[None]:
    """Within the block, controllers built without an explicit path use ``path``."""
    token = _PATH.set(check_qp_path(path))
    try:
        yield
    finally:
        _PATH.reset(token)


@dataclass(frozen=True)
class ClarabelData:
    """The data cvxpy hands Clarabel for one instance (``P`` upper triangular, as cvxpy's
    ``solve_via_data`` passes it) and the objective's constant term ``d``."""

    P: sp.csc_array
    q: np.ndarray
    A: sp.csc_array
    b: np.ndarray
    offset: float

    @property
    def vector(self) -> np.ndarray:
        """``(P.data, q, A.data, b, d)``, the layout of :class:`AffineDataMap`."""
        return np.concatenate([self.P.data, self.q, self.A.data, self.b, [self.offset]])

    def same_pattern(self, other: ClarabelData) -> bool:
        """Whether ``P`` and ``A`` have the sparsity pattern of ``other``'s."""
        return all(
            mine.shape == theirs.shape
            and np.array_equal(mine.indices, theirs.indices)
            and np.array_equal(mine.indptr, theirs.indptr)
            for mine, theirs in ((self.P, other.P), (self.A, other.A))
        )


def compile_instance(problem: cp.Problem, settings: dict) -> tuple[ClarabelData, dict]:
    """cvxpy's Clarabel data at the parameters' current values, and cvxpy's problem data
    (``dims``, ``param_prob``, ...)."""
    data, _, inverse = problem.get_problem_data(cp.CLARABEL, solver_opts=settings)
    if data.get("lower_bounds") is not None or data.get("upper_bounds") is not None:
        raise ValueError("variable bounds are not supported")
    P = sp.csc_array(sp.triu(data["P"]).tocsc())
    instance = ClarabelData(
        P,
        np.asarray(data["c"]),
        sp.csc_array(data["A"]),
        np.asarray(data["b"]),
        float(inverse[-1][cvxpy_settings.OFFSET]),
    )
    return instance, data


def _assign(parameters: Sequence[cp.Parameter], theta: np.ndarray) -> None:
    """Set the parameters' values from the flat vector ``theta`` (each raveled in C order)."""
    sizes = [p.size for p in parameters]
    for parameter, part in zip(parameters, np.split(theta, np.cumsum(sizes)[:-1]), strict=True):
        parameter.value = part.reshape(parameter.shape)


@dataclass(frozen=True)
class AffineDataMap:
    """``ClarabelData.vector`` as ``base + M theta``, stored as the rows that depend on
    ``theta`` (``dependent``) and their coefficients ``matrix``.

    Attributes:
        base: The data at ``theta = 0``.
        dependent: Indices of the entries that depend on ``theta``.
        matrix: Their coefficients, ``(len(dependent), len(theta))``.
        blocks: Where ``P`` (its nonzeros), ``q``, ``A`` (its nonzeros), ``b`` and ``d``
            are in the vector, by name.
    """

    base: np.ndarray
    dependent: np.ndarray
    matrix: np.ndarray
    blocks: dict[str, slice]

    @classmethod
    def of(
        cls, problem: cp.Problem, parameters: Sequence[cp.Parameter], settings: dict
    ) -> AffineDataMap:
        """The map of ``problem``: probed (:meth:`probe`), or the one probed before for a
        problem with the same data at ``theta = 0`` and the same parameter shapes (the
        caller checks it at a random ``theta``, which two different affine maps agree on
        with probability 0).

        Leaves the parameters' values changed (the caller restores them).
        """
        _assign(parameters, np.zeros(sum(p.size for p in parameters)))
        zero, _ = compile_instance(problem, settings)
        key = (
            tuple(p.shape for p in parameters),
            *(a.tobytes() for a in (zero.vector, zero.P.indices, zero.P.indptr)),
            *(a.tobytes() for a in (zero.A.indices, zero.A.indptr)),
        )
        if key not in _PROBED:
            _PROBED[key] = cls.probe(problem, parameters, settings, zero)
        return _PROBED[key]

    @classmethod
    def probe(
        cls,
        problem: cp.Problem,
        parameters: Sequence[cp.Parameter],
        settings: dict,
        zero: ClarabelData,
    ) -> AffineDataMap:
        """Read the map from cvxpy: the data at each unit vector, less ``zero`` (the data at
        ``theta = 0``). Leaves the parameters' values changed."""
        n = sum(p.size for p in parameters)
        base = zero.vector
        columns = np.empty((base.size, n))
        for i in range(n):
            _assign(parameters, np.eye(1, n, i)[0])
            probe, _ = compile_instance(problem, settings)
            if not probe.same_pattern(zero):
                raise RuntimeError("cvxpy's sparsity pattern depends on the parameter values")
            columns[:, i] = probe.vector - base
        dependent = np.flatnonzero(np.any(columns != 0.0, axis=1))
        ends = np.cumsum([zero.P.nnz, zero.q.size, zero.A.nnz, zero.b.size, 1])
        names = ("P", "q", "A", "b", "d")
        blocks = {
            k: slice(int(a), int(b)) for k, a, b in zip(names, [0, *ends], ends, strict=False)
        }
        return cls(base, dependent, columns[dependent], blocks)

    def varying(self) -> tuple[str, ...]:
        """The blocks among ``P, q, A, b`` that depend on ``theta``."""
        return tuple(
            name
            for name in ("P", "q", "A", "b")
            if np.any(
                (self.dependent >= self.blocks[name].start)
                & (self.dependent < self.blocks[name].stop)
            )
        )

    def __call__(self, theta: np.ndarray) -> np.ndarray:
        """``ClarabelData.vector`` at ``theta``."""
        vector = self.base.copy()
        vector[self.dependent] += self.matrix @ theta
        return vector


#: The maps probed so far, by the data at ``theta = 0`` and the parameter shapes.
_PROBED: dict[tuple, AffineDataMap] = {}


@dataclass(frozen=True)
class DirectSolution:
    """One solve of a :class:`DirectQP`.

    Attributes:
        status: cvxpy's status for Clarabel's (``"optimal"``, ``"solver_error"``, ...).
        values: The requested variables' values, in the order given to :class:`DirectQP`
            (``None`` when the status carries no solution, as cvxpy leaves ``value``).
        objective: Optimal value including the constant term (``nan`` without a solution).
        iterations: Clarabel's iteration count.
    """

    status: str
    values: tuple[np.ndarray, ...] | None
    objective: float
    iterations: int


class DirectQP:
    """Clarabel on the affine parameter-to-data map of a DPP ``problem`` (module docstring).

    Args:
        problem: A DPP problem whose ``parameters`` all have values: the instance on which
            the solver is built (and solved once, as cvxpy's first solve).
        parameters: Every parameter of ``problem``, in the order :meth:`solve` takes them.
        variables: The (vector) variables :meth:`solve` returns.
        settings: Clarabel settings, as keyword arguments of ``Problem.solve``.
    """

    def __init__(
        self,
        problem: cp.Problem,
        parameters: Sequence[cp.Parameter],
        variables: Sequence[cp.Variable],
        settings: dict | None = None,
    ) -> None:
        if not problem.is_dcp(dpp=True):  # type: ignore[call-arg]
            raise ValueError("the problem must be DPP to be compiled once")
        if sorted(p.id for p in parameters) != sorted(p.id for p in problem.parameters()):
            raise ValueError("parameters must list every parameter of the problem once")
        if any(p.value is None for p in parameters):
            raise ValueError("every parameter needs a value: the instance the solver is built on")
        if any(v.ndim > 1 for v in variables):
            raise ValueError("only vector variables can be returned")
        settings = dict(settings or {})
        self.parameters = tuple(parameters)
        self._size = sum(p.size for p in parameters)
        initial = np.concatenate([np.ravel(np.asarray(p.value, dtype=float)) for p in parameters])
        try:
            self.map = AffineDataMap.of(problem, parameters, settings)
            # The map must reproduce cvxpy's data away from the probed points too.
            _assign(parameters, np.random.default_rng(0).normal(size=self._size))
            self._check_affine(problem, settings)
        finally:
            _assign(parameters, initial)
        first, data = self._check_affine(problem, settings)
        columns = data["param_prob"].var_id_to_col
        self._columns = tuple(slice(columns[v.id], columns[v.id] + v.size) for v in variables)
        self._solver = clarabel.DefaultSolver(
            first.P,
            first.q,
            first.A,
            first.b,
            dims_to_solver_cones(data["dims"]),
            CLARABEL.parse_solver_opts(False, settings),
        )
        if not self._solver.is_data_update_allowed():
            raise RuntimeError("Clarabel does not allow data updates for this problem")
        self._solver.solve()
        # cvxpy's later solves update all of P, q, A, b, which rescales them with the stored
        # equilibration; do it once, and later only update the blocks that vary.
        self._update(first.vector, ("P", "q", "A", "b"))
        self._varying = self.map.varying()

    def _check_affine(self, problem: cp.Problem, settings: dict) -> tuple[ClarabelData, dict]:
        """cvxpy's data at the parameters' values, checked against the map's."""
        instance, data = compile_instance(problem, settings)
        theta = np.concatenate([np.ravel(np.asarray(p.value)) for p in self.parameters])
        if not np.allclose(self.map(theta), instance.vector, rtol=1e-12, atol=1e-12):
            raise RuntimeError("the parameter-to-data map does not reproduce cvxpy's data")
        return instance, data

    def _update(self, vector: np.ndarray, names: Sequence[str]) -> None:
        self._solver.update(**{name: vector[self.map.blocks[name]] for name in names})

    def solve(self, values: Sequence[np.ndarray]) -> DirectSolution:
        """Solve at the parameter values ``values`` (in the constructor's order; each array
        raveled in C order)."""
        theta = np.concatenate(values, axis=None)  # each raveled in C order
        if theta.shape != (self._size,):
            raise ValueError(f"expected {self._size} parameter values in all, got {theta.size}")
        vector = self.map(theta)
        self._update(vector, self._varying)
        solution = self._solver.solve()
        status = CLARABEL.STATUS_MAP.get(str(solution.status), cp.SOLVER_ERROR)
        if status not in cvxpy_settings.SOLUTION_PRESENT:
            return DirectSolution(status, None, float("nan"), solution.iterations)
        x = np.asarray(solution.x)
        return DirectSolution(
            status,
            tuple(x[c] for c in self._columns),
            solution.obj_val + vector[self.map.blocks["d"]][0],
            solution.iterations,
        )
