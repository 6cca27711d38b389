"""Every bounds method of the controllers by name: one parser of names, one table of families.

A method name is ``<family>`` or ``<family>_x<k>``: the family says which bounds (a row of
:data:`FAMILIES`), ``k >= 1`` computes them with ``k`` times the control time step, the
larger-``dt`` variant of the paper's references [1], [2] (Fig. 4b, 4d). A family whose name
ends with its :attr:`Family.suffix` also takes the multiple before it
(``viability_x2_jerk_clip``). ``k > 1`` is accepted by the families with
:attr:`Family.multiples` only.

A family lists, per state its bounds are computed at (:data:`JOINT_STATE` ``(q, dq)``,
:data:`JERK_STATE` ``(q, dq, ddq_prev)``), the factory of its provider, from the folder of its
bounds model:

* :data:`JOINT_STATE`: ``(limits, dt, errors) -> (q, dq) -> (lb, ub)`` (the raw bounds of
  :data:`controllers.bounds.RawBounds`), wrapped by :func:`bounds_provider` into a
  :class:`controllers.bounds.BoundsProvider` for the joint-space (31) and task-space (33)
  controllers; the nominal families' in :mod:`controllers.nominal.providers`, the robust
  ones' in :mod:`controllers.robust.providers`;
* :data:`JERK_STATE`: ``(name, limits, dt, multiple) -> JerkMethod`` for the controller of a
  jerk-limited joint (:class:`controllers.jerk.controller.JerkJointSpaceController`), built by
  :func:`jerk_method`; in :mod:`controllers.jerk.providers` (for ``viability``, Algorithm 3
  ignoring the jerk limit).

Whether a method protects against an error model is its family's
(:attr:`Family.error_model`, :func:`takes_error_model`): a name says its family and its
multiple, and the family says the rest.

The joint-state methods know no jerk limit: like the core's functions they are built from,
:func:`bounds_provider` refuses limits with a finite ``dddq_max``
(:class:`core.InvalidLimitsError`, :func:`core.limits.refuse_jerk_limits`); give it
``limits.without_jerk_limits()`` to ignore the jerk limit on purpose, or use the
jerk-limited methods of :func:`jerk_method`.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any, NamedTuple

from core import JointLimits
from core.limits import check_time_step, refuse_jerk_limits

from .bounds import BoundsProvider, time_step_multiple
from .jerk.providers import (
    Algorithm3,
    FrankaLimitRate,
    JerkMethod,
    JerkViability,
    KLimits,
    RateLimiter,
    Ruckig,
)
from .nominal.providers import Viability, braking, naive, settling_viability
from .robust.providers import RobustViability, TightenedViability

#: The state of a joint-space controller: positions and velocities.
JOINT_STATE = ("q", "dq")
#: The state of a jerk-limited joint: positions, velocities and the acceleration held over
#: the previous step.
JERK_STATE = ("q", "dq", "ddq_prev")


@dataclass(frozen=True)
class Family:
    """A family of bounds methods: its providers, and what its names may carry.

    Attributes:
        name: The family's name, the method name without ``_x<k>``.
        providers: Per state (:data:`JOINT_STATE`, :data:`JERK_STATE`), the factory of its
            provider at that state (module docstring).
        multiples: Whether a time-step multiple ``k > 1`` is accepted.
        error_model: Whether its bounds protect against an error model (the ``errors`` of
            :func:`bounds_provider`).
        suffix: The end of ``name`` that may follow ``_x<k>`` (``"_jerk_clip"``), or ``""``.
    """

    name: str
    providers: Mapping[tuple[str, ...], Callable[..., Any]]
    multiples: bool = True
    error_model: bool = False
    suffix: str = ""


#: Every family of bounds methods, by name.
FAMILIES: dict[str, Family] = {
    family.name: family
    for family in (
        # nominal: controllers.nominal.providers (and Algorithm 3 on a jerk-limited joint)
        Family("naive", {JOINT_STATE: naive}),
        Family("viability", {JOINT_STATE: Viability, JERK_STATE: Algorithm3}),
        Family("viability_settle", {JOINT_STATE: settling_viability}),
        Family("braking", {JOINT_STATE: braking}),
        # robust: controllers.robust.providers
        Family("robust_viability", {JOINT_STATE: RobustViability}, error_model=True),
        Family("tightened_viability", {JOINT_STATE: TightenedViability}, error_model=True),
        # jerk-limited: controllers.jerk.providers
        Family(
            "viability_jerk_clip",
            {JERK_STATE: partial(Algorithm3, jerk_clip=True)},
            suffix="_jerk_clip",
        ),
        Family("rate_limiter", {JERK_STATE: RateLimiter}, multiples=False),
        Family("franka_limit_rate", {JERK_STATE: FrankaLimitRate}, multiples=False),
        Family("klimits", {JERK_STATE: KLimits}, multiples=False),
        Family(
            "klimits_hard_limits",
            {JERK_STATE: partial(KLimits, soft_limits=False)},
            multiples=False,
        ),
        Family("ruckig", {JERK_STATE: Ruckig}, multiples=False),
        Family("jerk_viability", {JERK_STATE: JerkViability}),
        Family(
            "jerk_viability_settle",
            {JERK_STATE: partial(JerkViability, settle=True)},
            multiples=False,
        ),
        Family(
            "jerk_viability_constant_velocity",
            {JERK_STATE: partial(JerkViability, envelope=False)},
            multiples=False,
        ),
    )
}

#: ``<head>_x<k><tail>``: the family is ``head + tail`` (``tail`` empty or its suffix).
_MULTIPLE = re.compile(r"(?P<head>[a-z]+(?:_[a-z]+)*)_x(?P<multiple>[0-9]+)(?P<tail>(?:_[a-z]+)*)")


class MethodName(NamedTuple):
    """A parsed method name: its family and its time-step multiple ``k``."""

    family: str
    multiple: int


def families(state: tuple[str, ...]) -> tuple[str, ...]:
    """The names of the families with a provider at ``state``, sorted."""
    return tuple(sorted(name for name, f in FAMILIES.items() if state in f.providers))


def _unknown(name: object, state: tuple[str, ...] | None = None) -> ValueError:
    known = families(state) if state is not None else tuple(sorted(FAMILIES))
    where = "" if state is None else f" at the state ({', '.join(state)})"
    return ValueError(
        f"unknown bounds method {name!r}: the families{where} are {', '.join(known)}, "
        "each optionally suffixed with _x<k> (k a positive integer), e.g. 'viability_x5'"
    )


def parse_method(name: str, state: tuple[str, ...] | None = None) -> MethodName:
    """Split ``"<family>[_x<k>]"`` into its family and time-step multiple ``k >= 1``; with
    ``state``, the family must have a provider at that state.

    Raises:
        ValueError: unknown family (the message lists the known ones, at ``state`` if
            given), malformed name, ``k < 1``, or ``k > 1`` for a family without multiples.
    """
    if not isinstance(name, str):
        raise _unknown(name, state)
    match = _MULTIPLE.fullmatch(name)
    family_name = name if match is None else match["head"] + match["tail"]
    family = FAMILIES.get(family_name)
    if family is None or (state is not None and state not in family.providers):
        raise _unknown(name, state)
    if match is None:
        return MethodName(family.name, 1)
    if match["tail"] not in ("", family.suffix):
        raise _unknown(name, state)
    multiple = int(match["multiple"])
    if multiple < 1:
        raise ValueError(f"time-step multiple of {name!r} must be at least 1, got {multiple}")
    if multiple > 1 and not family.multiples:
        with_multiples = ", ".join(sorted(n for n, f in FAMILIES.items() if f.multiples))
        raise ValueError(
            f"method {name!r}: family {family.name!r} takes no time-step multiple; "
            f"those that do: {with_multiples}"
        )
    return MethodName(family.name, multiple)


def _provider(name: str, state: tuple[str, ...]) -> tuple[MethodName, Family, Callable[..., Any]]:
    """The parsed ``name``, its family and the family's factory at ``state``."""
    parsed = parse_method(name, state)
    family = FAMILIES[parsed.family]
    return parsed, family, family.providers[state]


def takes_error_model(name: str) -> bool:
    """Whether the bounds of ``name`` (``"robust_viability_x2"``, ...) protect against an
    error model: its family's :attr:`Family.error_model` (the others ignore the errors)."""
    return FAMILIES[parse_method(name).family].error_model


def bounds_provider(name: str, limits: JointLimits, dt, errors=None) -> BoundsProvider:
    """Provider for ``name`` (``"naive"``, ``"viability_x5"``, ...) at control time step ``dt``,
    for a controller at the state ``(q, dq)``.

    ``errors`` is the error model of a family with one (see
    :class:`controllers.robust.providers.RobustViability`); the bounds of
    ``"robust_viability_x<k>"`` use ``k dt`` while the errors keep their meaning.

    Raises:
        ValueError: unknown method name or one without a provider at ``(q, dq)``, ``dt`` not
            finite and positive, or ``errors`` given to a method that does not use them;
            :class:`core.InvalidLimitsError` (``field="dddq_max"``) for limits with a finite
            jerk limit (module docstring).
    """
    parsed, family, factory = _provider(name, JOINT_STATE)
    bound_dt = parsed.multiple * check_time_step(dt)
    refuse_jerk_limits(limits, f"the bounds provider {name!r} (controllers.bounds_provider)")
    if errors is not None and not family.error_model:
        raise ValueError(f"method {name!r} takes no error model")
    with time_step_multiple(parsed.multiple):
        bounds = factory(limits, bound_dt, errors)
    return BoundsProvider(name, family.name, parsed.multiple, limits, bound_dt, bounds)


def jerk_method(name: str, limits: JointLimits, dt: float) -> JerkMethod:
    """The method ``name`` (``"jerk_viability"``, ``"viability_x2_jerk_clip"``, ...) for a
    jerk-limited joint: ``limits`` with ``dddq_max``, control step ``dt``.

    Raises:
        ValueError: unknown name or one without a method at ``(q, dq, ddq_prev)``, or limits
            without a finite jerk limit.
    """
    parsed, _, factory = _provider(name, JERK_STATE)
    method: JerkMethod = factory(name, limits, dt, parsed.multiple)
    return method
