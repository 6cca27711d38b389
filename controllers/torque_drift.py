"""Alias of :mod:`controllers.robust.torque_drift` under the name other code relies on
(``controllers.torque_drift.HeldTorqueDrift``): it only re-exports that module's public names."""

from .robust.torque_drift import (
    MARGIN,
    N_SUBSTEPS,
    SPEED_BANDS,
    DriftEstimate,
    HeldTorqueDrift,
    StepDrift,
    box_jerk,
    cached_drift_estimate,
    drift_box,
    estimate_drift,
    integrated_drift,
    jerk_terms,
)

__all__ = [
    "MARGIN",
    "N_SUBSTEPS",
    "SPEED_BANDS",
    "DriftEstimate",
    "HeldTorqueDrift",
    "StepDrift",
    "box_jerk",
    "cached_drift_estimate",
    "drift_box",
    "estimate_drift",
    "integrated_drift",
    "jerk_terms",
]
