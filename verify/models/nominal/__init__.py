"""The nominal model: Algorithm 3 at the states ``(q, dq)`` (:mod:`verify.models.nominal.model`)."""
