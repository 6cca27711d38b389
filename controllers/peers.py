"""The optional peer libraries the scenarios compare with (klimits and Ruckig, beside the
jerk-limited bounds): the ``peers`` extra.

The ``klimits`` and ``ruckig`` methods (:mod:`controllers.jerk.providers`) and the klimits
benchmark import them through :func:`import_peer`; a command that needs them checks first
(:func:`require`), so a missing peer is one line naming the extra to install instead of a
traceback or a run whose peer rows are errors.
"""

from __future__ import annotations

import importlib
from types import ModuleType

#: The optional peers by module name (the pinned versions are in ``pyproject.toml``).
PEERS = ("klimits", "ruckig")
#: How to install them.
INSTALL = "pip install -e '.[peers]'"


class MissingPeerError(ImportError):
    """An optional peer is not installed; the message names the extra that installs it."""


def import_peer(module: str) -> ModuleType:
    """The peer ``module``; :class:`MissingPeerError` if it cannot be imported."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingPeerError(
            f"the optional peer {module} is not installed: install the peers with `{INSTALL}`"
        ) from None


def require(modules: tuple[str, ...] = PEERS) -> None:
    """Import every peer of ``modules``; :class:`MissingPeerError` names the missing ones."""
    missing = []
    for module in modules:
        try:
            import_peer(module)
        except MissingPeerError:
            missing.append(module)
    if missing:
        raise MissingPeerError(
            f"the optional peer(s) {', '.join(missing)} are not installed: install them with "
            f"`{INSTALL}`"
        )
