"""The paper's claims, each judged on this project's artifacts (the jerk model's claims are
:mod:`verify.models.jerk_limited.claims`)."""
