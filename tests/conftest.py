"""Shared test configuration: explicit, deterministic hypothesis profiles.

``HYPOTHESIS_PROFILE=ci`` (what ``make test`` sets) derandomizes every property so that CI
runs are reproducible; ``dev`` explores more examples with fresh randomness.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=200,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=1000, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
