"""The provenance of a certificate: what produced it, recorded in ``provenance``.

The project's version, the git commit of the checkout the code runs from (absent when it is
not one), the versions of the solvers and numpy that produced the numbers (those installed),
and the digest of the store the certificate was built from
(:meth:`verify.store.CampaignStore.digest`).
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import re
import subprocess
from pathlib import Path

#: The distribution of this project (its version goes into the certificate).
PROJECT = "viability-bounds"
#: Distributions whose versions decide the numbers: the solvers and numpy (Ipopt is not a
#: distribution of its own: :func:`ipopt_version` reads the library CasADi bundles).
SOLVERS = ("casadi", "cvxpy", "clarabel", "numpy")


def _version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def ipopt_version() -> str | None:
    """The version of the Ipopt library bundled with CasADi, from its file name
    (``libipopt.so.3.14.19``, ``libipopt.3.14.19.dylib``); ``None`` if there is none."""
    spec = importlib.util.find_spec("casadi")
    if spec is None or not spec.submodule_search_locations:
        return None
    versions = []
    for directory in spec.submodule_search_locations:
        for path in Path(directory).glob("libipopt*"):
            match = re.fullmatch(r"libipopt(?:\.so)?\.(\d+\.\d+\.\d+)(?:\.dylib)?", path.name)
            if match:
                versions.append(tuple(int(x) for x in match.group(1).split(".")))
    return ".".join(map(str, max(versions))) if versions else None


def source_commit() -> str | None:
    """``git rev-parse HEAD`` of the checkout this code runs from, if it is one."""
    source = Path(__file__).resolve().parents[2]
    if not (source / ".git").exists():
        return None
    try:
        result = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=source,
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    commit = result.stdout.strip()
    return commit if result.returncode == 0 and commit else None


def provenance(store_digest: str) -> dict:
    """The project version, its commit (when run from a git checkout), the solver versions
    (those installed) and the digest of the store the certificate was built from."""
    out: dict = {"project": PROJECT, "version": _version(PROJECT)}
    commit = source_commit()
    if commit is not None:
        out["commit"] = commit
    solvers = {name: _version(name) for name in SOLVERS} | {"ipopt": ipopt_version()}
    out["solvers"] = {name: v for name, v in sorted(solvers.items()) if v is not None}
    out["store_digest"] = store_digest
    return out
