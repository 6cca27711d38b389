"""The deterministic partition of a campaign's states into tasks.

A task is a chunk of ``chunk_size`` consecutive states of one parameter set, to be solved by
every oracle of the campaign that applies to the set
(:meth:`verify.campaign.CampaignConfig.applicable`). The partition depends on the
configuration only, so a resumed or distributed run has the same tasks as a local one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from verify.campaign.config import CampaignConfig
from verify.sampling.strata import StateSample
from verify.sets.definition import ParameterSet

#: ``factory(name, params, **options) -> Oracle``: how a worker builds an oracle.
OracleFactory = Callable[..., object]


@dataclass(frozen=True)
class Task:
    """A chunk of states of one parameter set, to be solved by every oracle of ``oracles``.

    Picklable; ``factory`` must be a module-level callable (``None``: the registry).
    """

    task_id: str
    params: ParameterSet
    oracles: tuple[tuple[str, tuple[tuple[str, object], ...]], ...]
    indices: tuple[int, ...]
    #: The values of each state (the model's :attr:`~verify.models.base.BoundsModel.state_names`
    #: order), one tuple per index.
    states: tuple[tuple[float, ...], ...]
    factory: OracleFactory | None = None


def oracle_entries(config: CampaignConfig, params: ParameterSet) -> tuple:
    """``Task.oracles`` of ``params``: each applicable oracle's name with its options, sorted."""
    return tuple(
        (name, tuple(sorted(config.options_for(params, name).items())))
        for name in config.applicable(params)
    )


def state_task(
    task_id: str,
    params: ParameterSet,
    oracles: tuple,
    sample: StateSample,
    indices: Sequence[int],
    factory: OracleFactory | None = None,
) -> Task:
    """The task solving the states ``indices`` of ``sample`` with ``oracles``."""
    return Task(
        task_id,
        params,
        oracles,
        tuple(indices),
        tuple(sample.state(i) for i in indices),
        factory,
    )


def make_tasks(
    config: CampaignConfig,
    samples: dict[str, StateSample],
    factory: OracleFactory | None = None,
) -> list[Task]:
    """The deterministic partition: per set, chunks of ``chunk_size`` consecutive states."""
    tasks = []
    for params in config.parameter_sets:
        sample, oracles = samples[params.name], oracle_entries(config, params)
        for chunk, start in enumerate(range(0, len(sample), config.chunk_size)):
            indices = range(start, min(start + config.chunk_size, len(sample)))
            tasks.append(
                state_task(f"{params.name}#{chunk:04d}", params, oracles, sample, indices, factory)
            )
    return tasks
