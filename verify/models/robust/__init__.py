"""The robust model: the robust bounds at measured states ``(q, dq)``, its oracles and
their programs (:mod:`verify.models.robust.model`)."""
