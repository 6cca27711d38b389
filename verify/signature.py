"""Signing a campaign with a user's key: ``DIR/signature.json``, an HMAC-SHA256.

The store's row digests and the store digest of the certificate are *unkeyed* SHA-256: they
detect accidents (a truncated copy, a bit flip, a hand edit that forgets the digest, a store
of another campaign), not forgery: whoever can edit a row can recompute its digest. With a
key, a campaign is also signed: ``signature.json`` holds
``HMAC-SHA256(key, store digest | SHA-256 of certificate.json)`` (the certificate part empty
while the campaign runs), written by ``certify`` at every commit of finished tasks and with
the certificate. Without the key nobody can sign a changed store, so with the key set

* ``audit`` checks the signature first and fails (exit 1) on a missing or wrong one without
  re-solving anything;
* ``certify --resume`` refuses (exit 2) a store whose signature is missing or wrong.

The key is the bytes of the file named by ``VIABILITY_BOUNDS_KEY_FILE`` (a regular file of
at most 64 KiB) or the UTF-8 text of ``VIABILITY_BOUNDS_KEY`` (not both); without either
nothing is signed or checked. The signature says who could have written the campaign (a
holder of the key), not that its numbers are right: that is what ``audit``'s re-solves
check.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import stat
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from verify.artifacts import registry
from verify.output import write_file
from verify.sets.definition import ConfigError

KEY_ENV = "VIABILITY_BOUNDS_KEY"
KEY_FILE_ENV = "VIABILITY_BOUNDS_KEY_FILE"
SIGNATURE_NAME = registry.SIGNATURE.file
CERTIFICATE_NAME = registry.CERTIFICATE.file
ALGORITHM = "HMAC-SHA256"
#: The largest key file read [bytes]: a key is a secret of a few dozen bytes.
MAX_KEY_BYTES = 1 << 16


def load_key(environ: Mapping[str, str] | None = None) -> bytes | None:
    """The signing key of the environment (see the module docstring), or ``None``.

    Raises:
        ConfigError: both variables set, an empty key, or a key file that cannot be read.
    """
    found = os.environ if environ is None else environ
    text, file = found.get(KEY_ENV), found.get(KEY_FILE_ENV)
    if text is not None and file is not None:
        raise ConfigError(f"set {KEY_ENV} or {KEY_FILE_ENV}, not both")
    if file is not None:
        key, where = _read_key_file(file), f"{KEY_FILE_ENV}={file}"
    elif text is not None:
        key, where = text.encode("utf-8"), KEY_ENV
    else:
        return None
    if not key.strip():
        raise ConfigError(f"{where}: the key is empty")
    return key


def _read_key_file(file: str) -> bytes:
    """The bytes of the key file: a regular file of at most :data:`MAX_KEY_BYTES` (never an
    endless device such as ``/dev/zero``)."""
    where = f"{KEY_FILE_ENV}={file}"
    try:
        with open(
            os.open(file, os.O_RDONLY | os.O_NONBLOCK), "rb"
        ) as handle:  # a FIFO never blocks
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise ConfigError(f"{where}: the key file is not a regular file")
            key = handle.read(MAX_KEY_BYTES + 1)
    except OSError as error:
        raise ConfigError(f"{where}: cannot read the key file ({error.strerror})") from None
    if len(key) > MAX_KEY_BYTES:
        raise ConfigError(f"{where}: the key file is larger than {MAX_KEY_BYTES} bytes")
    return key


def _certificate_hash(certificate: Path | None) -> str:
    return "" if certificate is None else hashlib.sha256(certificate.read_bytes()).hexdigest()


def _mac(key: bytes, store_digest: str, certificate_hash: str) -> str:
    message = json.dumps([ALGORITHM, store_digest, certificate_hash]).encode()
    return hmac.new(key, message, hashlib.sha256).hexdigest()


def sign(out: Path, key: bytes, store_digest: str, certificate: Path | None = None) -> Path:
    """Write ``out/signature.json`` for the store of ``store_digest`` (and ``certificate``)."""
    certificate_hash = _certificate_hash(certificate)
    data = {
        "algorithm": ALGORITHM,
        "store_digest": store_digest,
        "certificate_sha256": certificate_hash,
        "mac": _mac(key, store_digest, certificate_hash),
    }
    return write_file(Path(out) / SIGNATURE_NAME, json.dumps(data, indent=2) + "\n")


@dataclass(frozen=True)
class SignatureCheck:
    """The verdict on ``signature.json``: ``ok`` and one line saying why."""

    ok: bool
    line: str


def check(out: Path, key: bytes, store_digest: str, finished: bool) -> SignatureCheck:
    """Whether ``out/signature.json`` signs, under ``key``, the store of ``store_digest`` and
    the certificate it names (``out/certificate.json``); ``finished``: the certificate must
    be signed too (a finished campaign), not only the store."""
    out = Path(out)
    path = out / SIGNATURE_NAME
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        mac, signed_store = str(data["mac"]), str(data["store_digest"])
        signed_certificate = str(data["certificate_sha256"])
        mac.encode("ascii")  # hmac.compare_digest takes ASCII strings only
    except FileNotFoundError:
        return SignatureCheck(False, f"signature: {path} is missing (the campaign is unsigned)")
    except (OSError, ValueError, KeyError, TypeError, RecursionError) as error:
        return SignatureCheck(False, f"signature: {path} is unreadable ({type(error).__name__})")
    certificate = out / CERTIFICATE_NAME
    if finished and not signed_certificate:
        return SignatureCheck(False, "signature: signs the store only, not the certificate")
    try:
        certificate_hash = _certificate_hash(certificate) if signed_certificate else ""
    except OSError:
        return SignatureCheck(False, f"signature: signs {certificate}, which is unreadable")
    if hmac.compare_digest(mac, _mac(key, store_digest, certificate_hash)):
        what = "store and certificate" if signed_certificate else "store"
        return SignatureCheck(True, f"signature: {ALGORITHM} of the {what} matches the key")
    if signed_store != store_digest:
        why = "the store changed since it was signed"
    elif signed_certificate != certificate_hash:
        why = "the certificate changed since it was signed"
    else:
        why = "another key signed it"
    return SignatureCheck(False, f"signature: does not match ({why})")


def remove(out: Path) -> None:
    """Remove ``out/signature.json`` (a fresh campaign replaces the store it signed)."""
    (Path(out) / SIGNATURE_NAME).unlink(missing_ok=True)
