"""What judges a stored campaign, recomputed from its rules instead of read from its store.

Beside the oracles' answers, a store holds the numbers they are judged with: the
configuration (the ``boundary_slack`` of :func:`verify.certificate.rules.is_borderline`, the
options and horizon of every oracle on every set) and the tolerance of every oracle on every
set (the ``tolerances`` table). None of them is a measurement. They follow from what the
command line sets -- the parameter sets, ``--samples``, ``--seed``, ``--oracles`` and
``--chunk-size`` -- through the code that computed them at certify time:
:class:`verify.campaign.CampaignConfig` (its defaults and
:meth:`~verify.campaign.CampaignConfig.options_for`) and each oracle's
:meth:`~verify.oracles.base.Oracle.tolerance`, built from the set and those options. The
store's digests are unkeyed, so a forger can rewrite all of them together with a forged
answer; ``audit`` therefore takes none of them from the store: :func:`rule_config` rebuilds
the configuration from the command-line fields, the tolerances come from the oracles it
builds to re-solve, and a stored value that differs is itself a disagreement
(:func:`check_config`, :func:`check_tolerances`).

A stored configuration whose command-line fields cannot be a campaign's (an unknown oracle,
a number that is no finite float, more than :data:`verify.campaign.config.MAX_SAMPLES`
states, a slack that is not a number) is a :class:`verify.store.StoreError` naming the field.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from verify.campaign.config import MAX_SAMPLES, CampaignConfig
from verify.oracles import ORACLES
from verify.sets.config_file import parse_parameter_sets
from verify.sets.definition import ConfigError, ParameterSet, finite_float
from verify.store import StoreError, config_differences

#: Disagreements a check line names before it abbreviates.
NAMED = 3


def _integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _show(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _field(config: dict, name: str, path: Path, valid, wanted: str):
    """``config[name]`` if ``valid`` accepts it, else a one-line :class:`StoreError`."""
    if name not in config:
        raise StoreError(f"{path}: the stored configuration has no field {name!r}")
    value = config[name]
    if not valid(value):
        raise StoreError(
            f"{path}: stored configuration field {name!r} must be {wanted}, got {_show(value)}"
        )
    return value


def rule_config(config: dict, path: Path) -> CampaignConfig:
    """The configuration the rules give for the command-line fields of ``config``.

    The parameter sets, samples, seed, oracles and chunk size are read (and validated) from
    the stored configuration; everything else is :class:`CampaignConfig`'s, as ``certify``
    sets it. ``boundary_slack`` and ``horizon_factor_outside_11`` are only checked to be
    numbers here: :func:`check_config` compares their values with the rules'.

    Raises:
        StoreError: a field that no campaign can have, naming it.
    """
    tables = _field(config, "parameter_sets", path, lambda v: isinstance(v, list), "a list")
    try:
        where = f"{path} (stored configuration)"
        sets: list[ParameterSet] = parse_parameter_sets({"parameter_sets": tables}, where)
    except ConfigError as error:
        raise StoreError(str(error)) from None
    samples = _field(
        config,
        "samples",
        path,
        lambda v: _integer(v) and 1 <= v <= MAX_SAMPLES,
        f"an integer from 1 to {MAX_SAMPLES} (states per set)",
    )
    seed = _field(config, "seed", path, lambda v: _integer(v) and v >= 0, "an integer >= 0")
    oracles = _field(
        config,
        "oracles",
        path,
        lambda v: (
            isinstance(v, list)
            and bool(v)
            and all(isinstance(o, str) and o in ORACLES for o in v)
            and len(set(v)) == len(v)
        ),
        f"a non-empty list of distinct oracles of {sorted(ORACLES)}",
    )
    chunk_size = _field(
        config,
        "chunk_size",
        path,
        lambda v: _integer(v) and 1 <= v <= MAX_SAMPLES,
        f"an integer from 1 to {MAX_SAMPLES}",
    )
    _field(config, "boundary_slack", path, lambda v: finite_float(v) is not None, "a finite number")
    _field(config, "horizon_factor_outside_11", path, _integer, "an integer")
    try:
        return CampaignConfig(
            parameter_sets=tuple(sets),
            samples=samples,
            seed=seed,
            oracles=tuple(oracles),
            chunk_size=chunk_size,
        )
    except ConfigError as error:
        raise StoreError(f"{path}: stored configuration: {error}") from None


def check_config(stored: dict, rules: CampaignConfig) -> tuple[bool, str]:
    """The stored configuration against the rules' (slack, horizons, options, versions)."""
    differ = config_differences(stored, rules.as_dict())
    if differ:
        named = "; ".join(d.replace(", requested ", ", the rules give ") for d in differ[:NAMED])
        more = f" and {len(differ) - NAMED} more" if len(differ) > NAMED else ""
        return False, f"configuration: {len(differ)} field(s) differ from the rules: {named}{more}"
    return True, (
        f"configuration: the rules' (boundary slack {rules.boundary_slack:g}, the horizons "
        "and options of CampaignConfig)"
    )


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def check_tolerances(
    stored: dict[tuple[str, str], tuple[float, str]],
    recomputed: dict[tuple[str, str], tuple[float, str]],
) -> tuple[bool, str]:
    """Every stored tolerance (value and justification) against the one recomputed by its
    oracle; a pair missing on either side differs too."""
    differ = []
    for key in sorted(set(stored) | set(recomputed)):
        old, new = stored.get(key), recomputed.get(key)
        if old is None or new is None or not (_same(old[0], new[0]) and old[1] == new[1]):
            show = lambda t: "none" if t is None else f"{t[0]:.3g}"  # noqa: E731
            value = f"stored {show(old)}, recomputed {show(new)}"
            if old is not None and new is not None and _same(old[0], new[0]):
                value = "justification differs"
            differ.append(f"({key[0]}, {key[1]}) {value}")
    line = f"tolerances: {len(recomputed)} recomputed by the oracles, {len(differ)} differ"
    if differ:
        more = f" and {len(differ) - NAMED} more" if len(differ) > NAMED else ""
        return False, f"{line}: {'; '.join(differ[:NAMED])}{more}"
    return True, line
