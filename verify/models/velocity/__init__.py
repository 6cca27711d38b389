"""The velocity model: the next command of a velocity-commanded joint (``core.velocity_bounds``)."""
