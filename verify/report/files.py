"""The files ``report`` writes: regular files it creates inside ``--out``, and nothing else.

``--out`` is the user's directory, which may hold anything, symlinks included. The report
therefore

* writes every file (:func:`verify.output.write_file`) into a new temporary file beside it
  and renames that over the target: a rename replaces a directory entry, so a symlink or
  hard link at the target's name never leads the write to another file; a symlink there is
  refused
  (:class:`~verify.output.OutputFileError`), never replaced;
* refuses a ``figures`` directory that is a symlink or not a directory (:func:`figure_dir`);
* deletes only the files the previous report listed in its manifest ``.report-files``
  (:func:`remove_previous`, :func:`record`), and of them only those still regular files
  inside ``--out``: a file it did not write is never deleted, whatever its name.

Figure names come from set names through :func:`figure_name`, which maps distinct names to
distinct file names (and never to a path).
"""

from __future__ import annotations

import json
import stat
from collections.abc import Iterable
from pathlib import Path, PurePosixPath

from verify.artifacts import registry
from verify.output import OutputFileError, write_file

#: The list of the files the last report wrote, relative to ``--out``.
MANIFEST = ".report-files"
#: Characters a figure name keeps as they are; every other byte is written ``-XX`` (hex).
NAME_CHARACTERS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_")


def figure_name(prefix: str, name: str) -> str:
    """``PREFIX_NAME.png`` with ``name`` encoded injectively: letters, digits and ``_`` stay,
    every other UTF-8 byte becomes ``-XX`` (so ``v-1`` is ``v-2d1`` and ``v_1`` stays ``v_1``:
    distinct sets never share a figure, and no name leaves the figure directory)."""
    encoded = "".join(
        c if c in NAME_CHARACTERS else "".join(f"-{b:02x}" for b in c.encode("utf-8", "replace"))
        for c in name
    )
    return f"{prefix}_{encoded}.png"


def figure_dir(out: Path) -> Path:
    """``out/figures``, created if absent; a symlink or a file there is refused."""
    path = Path(out) / registry.FIGURE_DIR
    try:
        mode = path.lstat().st_mode
    except FileNotFoundError:
        path.mkdir()
        return path
    if stat.S_ISLNK(mode) or not stat.S_ISDIR(mode):
        raise OutputFileError(
            f"{path} is {'a symlink' if stat.S_ISLNK(mode) else 'not a directory'}; the report "
            "writes its figures only into a directory of its own: remove it or choose another "
            "--out"
        )
    return path


def _listed(out: Path) -> list[str]:
    """The relative paths of the previous manifest that are safe to touch (no ``..``, no
    absolute path, at most ``figures/NAME``); a missing or unreadable manifest lists none."""
    manifest = Path(out) / MANIFEST
    try:
        if not stat.S_ISREG(manifest.lstat().st_mode):
            return []
        entries = json.loads(manifest.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return []
    safe = []
    for entry in entries if isinstance(entries, list) else []:
        parts = PurePosixPath(entry).parts if isinstance(entry, str) else ()
        where = len(parts) == 1 or (len(parts) == 2 and parts[0] == registry.FIGURE_DIR)
        if where and all(part not in ("", ".", "..") and "\\" not in part for part in parts):
            safe.append(entry)
    return safe


def remove_previous(out: Path) -> None:
    """Delete the files the previous report wrote (its manifest), where still regular files
    (no deletion goes through a symlinked figure directory), and empty the manifest."""
    out = Path(out)
    figures_linked = (out / registry.FIGURE_DIR).is_symlink()
    for entry in _listed(out):
        path = out / entry
        try:
            inside_figures = len(PurePosixPath(entry).parts) == 2
            if stat.S_ISREG(path.lstat().st_mode) and not (inside_figures and figures_linked):
                path.unlink()
        except OSError:
            continue
    if (out / MANIFEST).exists() or (out / MANIFEST).is_symlink():
        write_file(out / MANIFEST, "[]\n")


def record(out: Path, written: Iterable[Path]) -> None:
    """Add ``written`` (paths inside ``out``) to the manifest of the files the report wrote."""
    out = Path(out)
    entries = dict.fromkeys(_listed(out))
    for path in written:
        entries[Path(path).relative_to(out).as_posix()] = None
    write_file(out / MANIFEST, json.dumps(sorted(entries), indent=1) + "\n")
