"""The studies behind the report, each a stage writing one artifact.

* :mod:`~verify.studies.horizon`: the truncated (4) against its horizon (SOCP oracle);
* :mod:`~verify.studies.conservativeness`: the heuristics against the exact interval;
* :mod:`~verify.studies.outside_11`: the counterexamples of the sets violating (11);
* :mod:`~verify.studies.regions`: the Fig. 3 map of the active upper bound.
"""
