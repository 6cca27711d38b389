"""The settling models (nominal and jerk-limited): the settling bounds, their built-in sets,
oracles and exact endpoint checks (:mod:`verify.models.settle.model`)."""
