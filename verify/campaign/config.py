"""The configuration of a certification campaign: everything that determines its rows.

The configuration is stored in the campaign's SQLite store (``--resume`` refuses a store of
another configuration) and copied into the certificate.

An oracle of the campaign that does not apply to a set (:func:`verify.oracles.not_applicable`)
is left out of that set's tasks and options; the set keeps at least two applicable oracles
(one if the campaign asks for one), else the configuration is refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from verify.oracles import HORIZON_OPTION, HORIZON_ORACLES, split_applicable
from verify.sampling.strata import SAMPLER_VERSION
from verify.sets.definition import ConfigError, ParameterSet

#: The oracles of a default campaign (names of ``verify.oracles.ORACLES``).
DEFAULT_ORACLES = ("ipopt", "socp", "dense")
#: Horizon outside condition (11), in multiples of ``N*``: ``N*`` is only guaranteed to be
#: long enough to stop under (11), so sets violating it get a longer inner horizon.
HORIZON_FACTOR_OUTSIDE_11 = 4
#: States per task.
DEFAULT_CHUNK_SIZE = 20
#: The longest stopping horizon ``N*`` a campaign with horizon oracles accepts: they solve
#: a problem of ``N*`` steps (``horizon_factor N*`` outside (11)) per state.
MAX_STOPPING_STEPS = 10_000
#: The most states per set a campaign accepts: at about 0.1 s per state for the three
#: oracles, these take hours per set; a stored configuration asking for more (which would
#: keep the sampler busy for ever) is refused by ``audit`` as a store error.
MAX_SAMPLES = 100_000

CONFIG_VERSION = 1


@dataclass(frozen=True)
class CampaignConfig:
    """Everything that determines the rows of a campaign (and nothing that does not).

    Attributes:
        parameter_sets: The sets to certify (unique names).
        samples: States per parameter set.
        seed: Seed of the sampler.
        oracles: Oracle names (each runs on the sets it applies to, :meth:`applicable`).
        oracle_options: Extra options per oracle name, passed to ``build_oracle``.
        chunk_size: States per task.
        horizon_factor: Horizon of the horizon oracles outside (11), in multiples of ``N*``.
        boundary_slack: States whose viability margin
            (:func:`verify.sets.viability.viability_margin`, in units of ``dq_max``) is below
            this, and whose interval is (nearly) one point, are *borderline*: an oracle may
            call them feasible or infeasible without failing, see
            :func:`verify.certificate.rules.is_borderline`.
    """

    parameter_sets: tuple[ParameterSet, ...]
    samples: int
    seed: int = 0
    oracles: tuple[str, ...] = DEFAULT_ORACLES
    oracle_options: dict = field(default_factory=dict)
    chunk_size: int = DEFAULT_CHUNK_SIZE
    horizon_factor: int = HORIZON_FACTOR_OUTSIDE_11
    boundary_slack: float = 1e-6

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameter_sets", tuple(self.parameter_sets))
        object.__setattr__(self, "oracles", tuple(self.oracles))
        if not self.parameter_sets:
            raise ConfigError("a campaign needs at least one parameter set")
        names = [p.name for p in self.parameter_sets]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ConfigError(f"duplicate parameter set names: {duplicates}")
        if not 1 <= self.samples <= MAX_SAMPLES:
            raise ConfigError(f"--samples must be between 1 and {MAX_SAMPLES}, got {self.samples}")
        if self.chunk_size < 1:
            raise ConfigError(f"chunk size must be >= 1, got {self.chunk_size}")
        if not self.oracles or len(set(self.oracles)) != len(self.oracles):
            raise ConfigError(f"oracles must be distinct and non-empty, got {self.oracles}")
        fewest = min(2, len(self.oracles))  # one oracle only when the campaign asks for one
        for p in self.parameter_sets:
            applicable = self.applicable(p)
            if len(applicable) < fewest:
                skipped = "; ".join(f"{o}: {why}" for o, why in self.not_applicable(p).items())
                raise ConfigError(
                    f"parameter set {p.name!r}: {len(applicable)} of the oracles "
                    f"{list(self.oracles)} apply to it, at least {fewest} needed to judge it "
                    f"(not applicable: {skipped}); add oracles that apply or leave the set out"
                )
            if not any(o in HORIZON_ORACLES for o in applicable):
                continue
            if p.stopping_steps > MAX_STOPPING_STEPS:
                raise ConfigError(
                    f"parameter set {p.name!r}: N* = {p.stopping_steps} steps to stop, "
                    f"more than the horizon oracles' {MAX_STOPPING_STEPS}; raise dt or ddq_max"
                )
            reason = p.model.horizon_scope(p)
            if reason is not None:  # every inner answer would be "outside scope"
                raise ConfigError(
                    f"parameter set {p.name!r}: the {p.model.name} inner horizon program cannot "
                    f"answer it ({reason.removeprefix('outside scope: ')}); lower "
                    f"{' or '.join(p.options)} or leave out the horizon oracles (--oracles dense)"
                )

    def applicable(self, params: ParameterSet) -> tuple[str, ...]:
        """The campaign's oracles that apply to ``params``, in campaign order."""
        return tuple(split_applicable(self.oracles, params)[0])

    def not_applicable(self, params: ParameterSet) -> dict[str, str]:
        """The campaign's oracles that do not apply to ``params``, each with the reason."""
        return split_applicable(self.oracles, params)[1]

    def options_for(self, params: ParameterSet, oracle: str) -> dict:
        """Options of ``oracle`` on ``params``: the horizon for horizon oracles, then extras.

        Under (11) the horizon is ``N* = params.stopping_steps`` (the inner value is exact
        from there on, see ``docs/design.md``) times the model's
        :attr:`~verify.models.base.BoundsModel.horizon_factor`; outside (11)
        ``horizon_factor * N*``.
        """
        options = {}
        if oracle in HORIZON_ORACLES:
            n_star = params.stopping_steps
            outside = not params.condition_11
            factor = self.horizon_factor if outside else params.model.horizon_factor
            options[HORIZON_OPTION] = factor * n_star
        options.update(self.oracle_options.get(oracle, {}))
        return options

    def as_dict(self) -> dict:
        """JSON-able form, stored in the campaign's ``meta`` table and the certificate."""
        return {
            "version": CONFIG_VERSION,
            "sampler_version": SAMPLER_VERSION,
            "seed": self.seed,
            "samples": self.samples,
            "chunk_size": self.chunk_size,
            "horizon_factor_outside_11": self.horizon_factor,
            "boundary_slack": self.boundary_slack,
            "oracles": list(self.oracles),
            "parameter_sets": [p.to_dict() for p in self.parameter_sets],
            "oracle_options": {
                p.name: {o: self.options_for(p, o) for o in self.applicable(p)}
                for p in self.parameter_sets
            },
        }
