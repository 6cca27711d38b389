"""The errors of core.exceptions: value errors whose fields survive pickling."""

import pickle

import numpy as np
import pytest

import core
from core import ErrorBounds, JointLimits
from core.robust.viability import empty_kernel_reasons

LIMITS = JointLimits([-1.0, -1.0], [1.0, 1.0], 2.0, 10.0)

#: Calls that fail at one raise site each, the error type and the fields it must carry.
FAILURES = [
    (
        lambda: JointLimits([-1.0, -1.0], [1.0, -2.0], 2.0, 10.0),
        core.InvalidLimitsError,
        {"field": "q_max", "joint": 1, "value": -2.0},
    ),
    (
        lambda: core.acc_bounds([0.0, 0.0], [0.0, np.inf], LIMITS, 0.01),
        core.InvalidStateError,
        {"field": "dq", "joint": 1, "value": np.inf},
    ),
    (
        lambda: core.acc_bounds([0.0, 0.0], [0.0, 0.0], LIMITS, -0.5),
        core.InvalidTimeStepError,
        {"field": "dt", "joint": None, "value": -0.5},
    ),
    (
        lambda: ErrorBounds(dq=[0.0, -3.0]),
        core.InvalidErrorBoundsError,
        {"field": "dq", "joint": 1, "value": -3.0},
    ),
    (
        lambda: core.AccBoundsCalculator(LIMITS, 0.01)([0.0, 0.0], [0.0, 0.0], out=[np.zeros(2)]),
        core.InvalidOutputError,
        {"field": "out", "joint": None, "value": None},
    ),
    (
        lambda: core.RobustAccBoundsCalculator(LIMITS, 0.01, ErrorBounds(ddq=[1.0, 10.0])),
        core.EmptyRobustKernelError,
        {"joint": 1, "ddq": 10.0, "q": 0.0, "dq": 0.0},
    ),
]


@pytest.mark.parametrize(
    ("call", "kind", "fields"), FAILURES, ids=[kind.__name__ for _, kind, _ in FAILURES]
)
def test_each_error_carries_its_fields_and_keeps_them_through_pickling(call, kind, fields):
    with pytest.raises(kind) as caught:
        call()
    error = caught.value
    assert isinstance(error, core.BoundsError) and isinstance(error, ValueError)
    assert {name: getattr(error, name) for name in fields} == fields
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is kind and str(copy) == str(error)
    assert vars(copy) == vars(error)


def test_the_refusal_names_a_reason_of_the_cores_own_list():
    errors = ErrorBounds(ddq=[1.0, 10.0])
    with pytest.raises(core.EmptyRobustKernelError) as caught:
        core.robust_acc_bounds([0.0, 0.0], [0.0, 0.0], LIMITS, 0.01, errors)
    reasons = empty_kernel_reasons(LIMITS, 0.01, errors)
    first = next(reason for reason, mask in reasons.items() if mask[1])
    assert caught.value.reason == first
