"""The robust model: problem (12) for every acceleration and state-estimation error allowed by
:class:`core.ErrorBounds` (docs/robust_bounds.md): the error model, the bounds and their
calculator, the robust viability kernel and condition, the invariant set, the kernel's side."""
