"""The paper's simulation scenarios: Fig. 4 (joint space) and Fig. 5 (task space).

Each scenario module exposes ``run(quick=False) -> ScenarioOutput`` (the metrics of every
bounds method and the trajectories, :class:`~controllers.scenarios.outputs.ScenarioOutput`)
and ``format_summary(summary) -> str``; each method's measurements are the typed metrics of
:mod:`controllers.scenarios.metrics`. The scenarios measure; judging the paper's claims on
their results is not their job.
"""
