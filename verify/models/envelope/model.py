"""The envelope model: :func:`core.jerk_acc_bounds` with a velocity envelope
(``core.JointLimits(..., velocity_envelope=)``) at the states ``(q, dq, ddq_prev)`` of a jerk
set with the keys of :mod:`verify.models.envelope.keys`; the sampler of
:mod:`verify.models.envelope.sampler`, the sandwich oracles of this folder
(``docs/envelope_oracles.md``), the jerk model's stopping horizon and condition."""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from verify.models.base import ClosedForm, EndpointChecks, StateShare
from verify.models.envelope.greedy import boundary_velocity
from verify.models.envelope.keys import ENVELOPE_KEYS, envelope_limits, has_envelope
from verify.models.envelope.sampler import sample_envelope_states
from verify.models.jerk_limited import viability_set
from verify.models.jerk_limited.keys import JERK_KEY
from verify.models.jerk_limited.model import JERK_SHARE, JerkModel
from verify.sampling.strata import StateSample
from verify.sets.definition import ParameterKey, ParameterSet

#: An envelope set's share of ``--samples``: a jerk set's, counted apart.
ENVELOPE_SHARE = StateShare("envelope", JERK_SHARE.rule, JERK_SHARE.budget)


def viability_margin(q, dq, ddq_prev, params: ParameterSet) -> np.ndarray:
    """Signed distance of each state to the boundary of the greedy envelope kernel /
    ``dq_max``: the smallest of ``dq*(q, a) - dq`` (upper side,
    :func:`verify.models.envelope.greedy.boundary_velocity`), its mirror for the lower side,
    ``dq_max - |dq|`` and the position margins over ``dt``."""
    q, dq, a = (np.asarray(x, dtype=float) for x in (q, dq, ddq_prev))
    if not q.size:
        return np.empty(0)
    mirrored = params.replace(
        **{
            "envelope_q_upper": -params.options["envelope_q_lower"],
            "envelope_q_lower": -params.options["envelope_q_upper"],
        },
        q_min=-params.q_max,
        q_max=-params.q_min,
    )
    terms = np.stack(
        [
            boundary_velocity(params, q, a) - dq,
            boundary_velocity(mirrored, -q, -a) + dq,
            params.dq_max - np.abs(dq),
            (params.q_max - q) / params.dt,
            (q - params.q_min) / params.dt,
        ]
    )
    return terms.min(axis=0) / params.dq_max


class JerkEnvelopeModel(JerkModel):
    """The jerk-limited bounds with a velocity envelope (a jerk set with the envelope keys)."""

    name = "jerk envelope"
    parameter_keys: ClassVar[tuple[ParameterKey, ...]] = (JERK_KEY, *ENVELOPE_KEYS)
    oracles: ClassVar[Mapping[str, str]] = {
        "ipopt": "verify.models.envelope.ipopt:EnvelopeIpoptHorizonOracle",
        "dense": "verify.models.envelope.greedy:EnvelopeGreedyOracle",
    }
    share = ENVELOPE_SHARE
    not_applicable: ClassVar[Mapping[str, str]] = {
        "socp": "Clarabel does not converge at the jerk SOCP's gaps of 1e-11 on a third of "
        "the envelope states and is inaccurate at looser ones (measured beside the campaign: "
        "docs/envelope_oracles.md)",
    }
    #: The inner and outer variants also bracket the envelope's layer (restriction and
    #: relaxation, :mod:`verify.models.envelope.program`): an inner value off the closed
    #: form inside the bracket is ``bracketed`` (:mod:`verify.certificate.rules`).
    sandwich = True
    definition: ClassVar[tuple[str, str] | None] = (
        "envelope_sets",
        "jerk sets with a velocity envelope (envelope_* keys, core.VelocityEnvelope): closed "
        "form core.jerk_acc_bounds on the limits with the envelope, viable = not repaired, "
        "margin from greedy braking with the envelope (verify.models.envelope.greedy); the "
        "horizon oracles' inner variant takes the envelope's square-root branch without its "
        "clamp at -margin (a restriction), the outer its concave envelope (a relaxation), "
        "so a state where they differ is bracketed; the dense oracle is the greedy "
        "reference with the envelope (docs/envelope_oracles.md)",
    )

    def applies(self, params: ParameterSet) -> bool:
        return has_envelope(params)

    def check(self, params: ParameterSet) -> None:
        """Refuse an envelope without a jerk limit, or with values no
        :class:`core.VelocityEnvelope` takes."""
        envelope_limits(params)

    def sample(self, params: ParameterSet, n: int, seed: int) -> StateSample:
        return sample_envelope_states(params, n, seed)

    def closed_form(self, params: ParameterSet, values: Mapping[str, np.ndarray]) -> ClosedForm:
        """:func:`verify.models.jerk_limited.viability_set.closed_form` on the limits with the
        envelope, and the envelope kernel's margin (:func:`viability_margin`)."""
        q, dq, a = values["q"], values["dq"], values["ddq_prev"]
        cf = viability_set.closed_form(q, dq, a, params, envelope_limits(params))
        margin = viability_margin(q, dq, a, params)
        return ClosedForm(cf.lb, cf.ub, cf.viable, cf.repaired, margin)

    def endpoint_checks(self) -> EndpointChecks | None:
        """None: the exact endpoint checks of the jerk model do not know the envelope."""
        return None
