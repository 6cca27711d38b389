"""The kernel ``Vc`` of a nominal set (eqs. (8)-(10)) and its closed form, Algorithm 3, as
the nominal sampler (:mod:`verify.sampling.strata`) and
:class:`verify.models.nominal.model.NominalModel` read them (:mod:`verify.sets.viability`)."""

from __future__ import annotations

import warnings

import numpy as np

import core
import core.paper
from verify.models.robust.keys import StateErrors
from verify.sets.definition import ParameterSet

#: The errors of a set without error bounds.
NO_ERRORS = StateErrors()


class NominalKernel:
    """``Vc`` of a set's one-joint limits (:mod:`core.paper`) and Algorithm 3."""

    def state_errors(self, params: ParameterSet) -> StateErrors:
        """No error bounds: the states are the true ones."""
        return NO_ERRORS

    def braking(self, params: ParameterSet) -> float:
        """``ddq_max``: the deceleration of full braking."""
        return params.ddq_max

    def upper_edge(self, q, params: ParameterSet) -> np.ndarray:
        """Largest viable velocity at ``q`` by (8)."""
        return core.paper.max_viable_velocity(np.asarray(q, dtype=float), params.limits)

    def lower_edge(self, q, params: ParameterSet) -> np.ndarray:
        """Smallest viable velocity at ``q`` by (9)."""
        return core.paper.min_viable_velocity(np.asarray(q, dtype=float), params.limits)

    def is_viable(self, q, dq, params: ParameterSet) -> np.ndarray:
        """:func:`core.is_viable` (``Vc``) at 1-D states."""
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        return core.is_viable(q[:, None], dq[:, None], params.limits)[:, 0]

    def viability_margin(self, q, dq, params: ParameterSet) -> np.ndarray:
        """The smallest of ``upper_edge(q) - dq``, ``dq - lower_edge(q)``, ``dq_max - |dq|``
        and the position margins over ``dt``, over ``dq_max``."""
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        terms = np.stack(
            [
                self.upper_edge(q, params) - dq,
                dq - self.lower_edge(q, params),
                params.dq_max - np.abs(dq),
                (params.q_max - q) / params.dt,
                (q - params.q_min) / params.dt,
            ]
        )
        return terms.min(axis=0) / params.dq_max

    def bounds_with_info(self, q, dq, params: ParameterSet) -> core.AccBounds:
        """Algorithm 3 with its intermediate results at states of shape ``(n, 1)``."""
        return core.acc_bounds_with_info(q, dq, params.limits, params.dt)

    def closed_form_info(self, q, dq, params: ParameterSet) -> core.AccBounds:
        """:meth:`bounds_with_info` at 1-D states, the :class:`core.ConditionWarning` silenced
        (the sets outside their condition are measured there on purpose)."""
        q, dq = np.asarray(q, dtype=float)[:, None], np.asarray(dq, dtype=float)[:, None]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", core.ConditionWarning)
            return self.bounds_with_info(q, dq, params)

    def upper_bound_region(self, q, dq, params: ParameterSet) -> np.ndarray:
        """The Fig. 3 region of the upper bound (:class:`core.paper.Region` values)."""
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        if not q.size:
            return np.empty(0, dtype=int)
        region = core.paper.upper_bound_region(q[:, None], dq[:, None], params.limits, params.dt)
        return np.asarray(region[:, 0], dtype=int)
