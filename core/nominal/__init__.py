"""The nominal model: Algorithm 3 (the exact solution of problem (12)), viability (8)-(10),
condition (11), each constraint of (12) on its own and the regions of Fig. 3. Its kernel is
the package's shared one, :mod:`core.kernel`, which the other models build on."""
