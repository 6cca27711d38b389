"""The deterministic partition of a campaign's states into tasks.

A task is a chunk of ``chunk_size`` consecutive states of one parameter set, to be solved by
every oracle of the campaign. The partition depends on the configuration only, so a resumed
or distributed run has the same tasks as a local one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from verify.campaign.config import CampaignConfig
from verify.parameter_set import ParameterSet
from verify.sampler import StateSample

#: ``factory(name, params, **options) -> Oracle``: how a worker builds an oracle.
OracleFactory = Callable[..., object]


@dataclass(frozen=True)
class Task:
    """A chunk of states of one parameter set, to be solved by every oracle.

    Picklable; ``factory`` must be a module-level callable (``None``: the registry).
    """

    task_id: str
    params: ParameterSet
    oracles: tuple[tuple[str, tuple[tuple[str, object], ...]], ...]
    indices: tuple[int, ...]
    q: tuple[float, ...]
    dq: tuple[float, ...]
    factory: OracleFactory | None = None
    #: The previous commands of a jerk set's states (``None``: no jerk limit).
    ddq_prev: tuple[float, ...] | None = None


def make_tasks(
    config: CampaignConfig,
    samples: dict[str, StateSample],
    factory: OracleFactory | None = None,
) -> list[Task]:
    """The deterministic partition: per set, chunks of ``chunk_size`` consecutive states."""
    tasks = []
    for params in config.parameter_sets:
        sample = samples[params.name]
        oracles = tuple(
            (name, tuple(sorted(config.options_for(params, name).items())))
            for name in config.oracles
        )
        for chunk, start in enumerate(range(0, len(sample), config.chunk_size)):
            stop = min(start + config.chunk_size, len(sample))
            tasks.append(
                Task(
                    f"{params.name}#{chunk:04d}",
                    params,
                    oracles,
                    tuple(range(start, stop)),
                    tuple(float(x) for x in sample.q[start:stop]),
                    tuple(float(x) for x in sample.dq[start:stop]),
                    factory,
                    None
                    if sample.ddq_prev is None
                    else tuple(float(x) for x in sample.ddq_prev[start:stop]),
                )
            )
    return tasks
