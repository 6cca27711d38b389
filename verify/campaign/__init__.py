"""The certification campaign, one job per module.

* :mod:`~verify.campaign.config`: :class:`CampaignConfig`, what determines the rows;
* :mod:`~verify.campaign.tasks`: the deterministic partition of the states into tasks;
* :mod:`~verify.campaign.worker`: a task solved by every oracle on a worker (cached oracles);
* :mod:`~verify.campaign.rows`: the worker's results joined with the state and Algorithm 3;
* :mod:`~verify.campaign.runner`: :func:`run_campaign`, from the sampler to the certificate.
"""

from verify.campaign.config import DEFAULT_CHUNK_SIZE, DEFAULT_ORACLES, CampaignConfig
from verify.campaign.runner import CampaignOutcome, run_campaign
from verify.campaign.tasks import Task, make_tasks
from verify.campaign.worker import run_task

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "DEFAULT_ORACLES",
    "CampaignConfig",
    "CampaignOutcome",
    "Task",
    "make_tasks",
    "run_campaign",
    "run_task",
]
