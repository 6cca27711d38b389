"""The output directory of a command: checked before anything is written, created only when a
run starts, and locked while a run writes into it.

The lock is ``DIR/verify.lock``, held with :func:`fcntl.flock` (exclusive, non-blocking) for
the whole run and holding the process id and command of its holder. The kernel releases a
``flock`` when its process dies, however it dies, so a lock file left by a killed run is not
held by anyone: the next run takes it over (and says so). Whether the lock is held is asked of
the lock itself, never inferred from the process id, which would mean nothing on another host
sharing the directory.

Files are written with :func:`write_file`: only regular files, never through a symlink; the
lock file is opened with ``O_NOFOLLOW`` and must be a regular file, so a symlink or a FIFO at
``DIR/verify.lock`` is refused (:class:`OutputFileError`), never written through.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import stat
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from verify.artifacts.registry import ArtifactSpec
from verify.sets.definition import ConfigError

LOCK_NAME = "verify.lock"


class OutputError(ConfigError):
    """``--out`` cannot be used (a file, under a file, unwritable); the message says why."""


class OutputFileError(OutputError):
    """A path a command would write is a symlink or not a regular file (exit 2)."""


class LockError(OutputError):
    """Another run holds the lock of the output directory; the message names it."""


def check_out_dir(path: Path) -> None:
    """Refuse an ``--out`` that is not, and cannot become, a writable directory (no writes)."""
    if "\x00" in str(path):
        raise OutputError(f"--out {str(path)!r}: a directory name cannot hold a NUL character")
    if path.exists() and not path.is_dir():
        raise OutputError(f"--out {path}: exists and is not a directory; choose a directory")
    ancestor = path
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(f"--out {path}: {ancestor} is a file, not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputError(f"--out {path}: {ancestor} is not writable; choose another --out")


def check_inputs(out: Path, specs: Sequence[ArtifactSpec], reader: str) -> None:
    """Refuse an ``out`` that holds none of the artifacts ``specs`` (a typo in ``--out``, or no
    stage run yet) for a ``reader`` that would otherwise write an empty result (no writes).

    Raises:
        OutputError: names the artifacts and the commands that make them.
    """
    if out.is_dir() and any(os.path.lexists(out / spec.file) for spec in specs):
        return
    where = "holds none of" if out.is_dir() else "does not exist; it needs"
    files = ", ".join(spec.file for spec in specs)
    commands = ", ".join(dict.fromkeys(f"`{spec.hint()}`" for spec in specs))
    raise OutputError(
        f"--out {out} {where} the artifacts {reader} reads ({files}); make them with "
        f"{commands}, or all of them with `python -m verify all`"
    )


def make_out_dir(path: Path) -> Path:
    """Create ``path`` (and its parents) after :func:`check_out_dir`."""
    check_out_dir(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OutputError(
            f"--out {path}: cannot create the directory ({error.strerror}); choose another --out"
        ) from None
    return path


def _refusal(path: Path, what: str) -> str:
    return (
        f"{path} {what}; commands write only regular files of their own: remove it or "
        "choose another --out"
    )


def check_target(path: Path) -> None:
    """Refuse (:class:`OutputFileError`) a ``path`` that is a symlink or not a regular file."""
    try:
        mode = path.lstat().st_mode
    except FileNotFoundError:
        return
    if stat.S_ISLNK(mode):
        raise OutputFileError(_refusal(path, "is a symlink"))
    if not stat.S_ISREG(mode):
        raise OutputFileError(_refusal(path, "exists and is not a regular file"))


def write_file(path: Path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` through a new temporary file beside it, renamed over it: a
    rename replaces the directory entry, so a symlink or hard link at ``path`` never leads
    the write to another file, and a reader never sees half a file. A symlink or a
    non-regular file at ``path`` is refused (:func:`check_target`), never replaced."""
    path = Path(path)
    check_target(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(payload)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def _holder(fd: int) -> dict:
    os.lseek(fd, 0, os.SEEK_SET)
    text = os.read(fd, 4096).decode("utf-8", "replace")
    try:
        data = json.loads(text)
    except (ValueError, RecursionError):  # a stale lock file of any content
        return {}
    return data if isinstance(data, dict) else {}


class OutputLock:
    """``with OutputLock(directory, "certify"):`` -- the directory's lock, held for the block.

    Raises:
        LockError: another process holds it (the message names its pid and command).
        OutputError: the lock file cannot be created.
    """

    def __init__(
        self, directory: Path, command: str, log: Callable[[str], None] | None = None
    ) -> None:
        self.path = Path(directory) / LOCK_NAME
        self.command = command
        self.log = log or (lambda _message: None)
        self.fd: int | None = None

    def __enter__(self) -> OutputLock:
        while True:
            fd = self._open()
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _holder(fd)
                os.close(fd)
                raise LockError(
                    f"{self.path.parent} is in use by process {holder.get('pid', '?')} "
                    f"({holder.get('command', 'another run')}); wait for it to finish or "
                    "choose another --out"
                ) from None
            # The file may have been released and unlinked between open and flock.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        stale = _holder(fd)
        if stale:
            self.log(
                f"took over the lock left by process {stale.get('pid', '?')} "
                f"({stale.get('command', '?')}), which no longer holds it"
            )
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps({"pid": os.getpid(), "command": self.command}).encode(), 0)
        self.fd = fd
        return self

    def _open(self) -> int:
        """The lock file, created if absent; a symlink or non-regular file is refused."""
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK, 0o644)
        except OSError as error:
            if error.errno == errno.ELOOP:  # O_NOFOLLOW met a symlink
                raise OutputFileError(_refusal(self.path, "is a symlink")) from None
            raise OutputError(
                f"{self.path}: cannot create the lock file ({error.strerror}); choose another --out"
            ) from None
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            os.close(fd)
            raise OutputFileError(_refusal(self.path, "exists and is not a regular file"))
        return fd

    def __exit__(self, *exc) -> None:
        if self.fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)
        finally:
            os.close(self.fd)
            self.fd = None
