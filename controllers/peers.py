"""The optional peer libraries the scenarios compare with and the limits plug into: the
``peers`` extra (klimits and Ruckig beside the jerk-limited bounds; pink, mink and MuJoCo, with
the QP solvers they call, for differential inverse kinematics).

The ``klimits`` and ``ruckig`` methods (:mod:`controllers.jerk.providers`) and the klimits
benchmark import them through :func:`import_peer`; a command that needs them checks first
(:func:`require`), so a missing peer is one line naming the extra to install instead of a
traceback or a run whose peer rows are errors. A class built on a peer's base class
(:mod:`controllers.ik`) takes its base from :func:`peer_class`, so that its module imports
without the peer and the class raises :class:`MissingPeerError` when constructed.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import NoReturn

#: The optional peers: module name -> the distribution that installs it (the pinned versions
#: are in ``pyproject.toml``).
PEERS = {
    "klimits": "klimits",
    "ruckig": "ruckig",
    "pink": "pin-pink",
    "qpsolvers": "qpsolvers",
    "mink": "mink",
    "mujoco": "mujoco",
    "daqp": "daqp",
}
#: How to install them.
INSTALL = "pip install -e '.[peers]'"


class MissingPeerError(ImportError):
    """An optional peer is not installed; the message names the extra that installs it."""


def _missing(module: str) -> MissingPeerError:
    return MissingPeerError(
        f"the optional peer {module} is not installed: install the peers with `{INSTALL}`"
    )


def import_peer(module: str) -> ModuleType:
    """The peer ``module``; :class:`MissingPeerError` if it cannot be imported."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise _missing(module) from None


def peer_class(module: str, name: str) -> type:
    """The class ``name`` of the peer's ``module``, to derive from; without the peer, a
    stand-in base whose construction raises :class:`MissingPeerError` naming the peer (the
    top-level package of ``module``)."""
    try:
        found: type = getattr(importlib.import_module(module), name)
    except ImportError:

        class Missing:
            def __new__(cls, *args: object, **kwargs: object) -> NoReturn:
                raise _missing(module.partition(".")[0])

        Missing.__name__ = Missing.__qualname__ = f"Missing{name}"
        return Missing
    return found


def require(modules: tuple[str, ...] = tuple(PEERS)) -> None:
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
