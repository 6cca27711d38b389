"""The base class of every artifact: a dataclass with a schema version and a JSON form.

``to_json`` turns the dataclass (nested dataclasses, lists, dicts, numbers) into plain JSON
values, with non-finite floats written as ``null`` (JSON has no NaN); ``from_json`` reads
them back into the annotated types and refuses a file written under another schema version.
A field declared with ``metadata=OMIT_NONE`` is left out of the JSON while it is ``None``, so
optional keys stay optional in the file.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import types
import typing
from pathlib import Path
from typing import Any, ClassVar, Self

from verify.artifacts.registry import ArtifactSpec
from verify.formatting import shortened

#: Field metadata: the key is omitted from the JSON while the value is ``None``.
OMIT_NONE = {"omit_none": True}
#: Field metadata of a ``dict`` field: its items are keys of the enclosing JSON object (in
#: the field's place), and reading takes every key that is not another field's.
FLATTEN = {"flatten": True}
#: The key under which every artifact stores its schema version.
SCHEMA_KEY = "schema_version"


class ArtifactError(ValueError):
    """An artifact is missing, unreadable or of another schema; the message says how to fix it."""


class MalformedArtifactError(ArtifactError):
    """An artifact file is there but is not what its writer writes: not JSON, a number no
    float holds (``1e400``, a 400-digit integer, ``NaN``), a value of the wrong type or a
    missing key. Readers treat it as an error (exit 2), never as an absent artifact."""


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"the number {shortened(text)} is out of the range of a float")
    return value


def _float_range_int(text: str) -> int:
    value = int(text)
    if abs(value) > sys.float_info.max:
        raise ValueError(f"the integer {shortened(text)} is out of the range of a float")
    return value


def _no_constant(text: str) -> float:
    raise ValueError(f"{text} is not a JSON number (non-finite values are written as null)")


def parse_json(text: str) -> Any:
    """``text`` as JSON whose every number is a finite float (see
    :class:`MalformedArtifactError`); :class:`ValueError` otherwise."""
    return json.loads(
        text,
        parse_float=_finite_float,
        parse_int=_float_range_int,
        parse_constant=_no_constant,
    )


def to_plain(value: Any) -> Any:
    """``value`` as JSON-able data (dataclasses as dicts, tuples as lists, NaN as ``None``)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out = {}
        for f in dataclasses.fields(value):
            item = getattr(value, f.name)
            if item is None and f.metadata.get("omit_none"):
                continue
            if f.metadata.get("flatten"):
                out.update(to_plain(item))
                continue
            out[f.name] = to_plain(item)
        return out
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalars
        return to_plain(value.item())
    return value


def from_plain(tp: Any, value: Any, where: str) -> Any:
    """``value`` (JSON data) converted to the annotated type ``tp``."""
    origin = typing.get_origin(tp)
    if tp is Any or tp is object:
        return value
    if origin in (types.UnionType, typing.Union):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return from_plain(inner[0], value, where) if len(inner) == 1 else value
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return dataclass_from_plain(tp, value, where)
    if origin is list:
        (item,) = typing.get_args(tp) or (Any,)
        return [from_plain(item, v, f"{where}[{i}]") for i, v in enumerate(_expect(list, value))]
    if origin is tuple:
        args = typing.get_args(tp)
        item = args[0] if args else Any
        return tuple(from_plain(item, v, where) for v in _expect(list, value))
    if origin is dict:
        _, item = typing.get_args(tp) or (str, Any)
        return {k: from_plain(item, v, f"{where}.{k}") for k, v in _expect(dict, value).items()}
    if tp is dict:
        return _expect(dict, value)
    if tp is float:
        if value is None:  # a non-finite float written as null
            return math.nan
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise MalformedArtifactError(
                f"{where}: expected a number, got {shortened(repr(value))}"
            )
        try:
            number = float(value)
        except OverflowError:
            raise MalformedArtifactError(
                f"{where}: the number {shortened(str(value))} is out of the range of a float"
            ) from None
        return number
    if tp in (int, str, bool):
        if not isinstance(value, tp) or (tp is int and isinstance(value, bool)):
            raise MalformedArtifactError(
                f"{where}: expected {tp.__name__}, got {shortened(repr(value))}"
            )
        return value
    return value


def _expect(kind: type, value: Any) -> Any:
    if not isinstance(value, kind):
        raise MalformedArtifactError(f"expected a JSON {kind.__name__}, got {type(value).__name__}")
    return value


def dataclass_from_plain(cls: type, data: Any, where: str) -> Any:
    """The dataclass ``cls`` from a JSON object; missing keys take the field's default."""
    data = _expect(dict, data)
    hints = typing.get_type_hints(cls)
    values = {}
    named = {f.name for f in dataclasses.fields(cls)}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        if f.metadata.get("flatten"):
            values[f.name] = {k: v for k, v in data.items() if k not in named}
        elif f.name in data:
            values[f.name] = from_plain(hints[f.name], data[f.name], f"{where}.{f.name}")
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise MalformedArtifactError(f"{where}: missing key {f.name!r}")
    return cls(**values)


class Artifact:
    """Mixin of the artifact dataclasses: JSON form, schema version, file in the registry.

    Subclasses set :attr:`SPEC` (the registry entry) and :attr:`SCHEMA_VERSION` (raise it
    whenever a key changes meaning or disappears).
    """

    SPEC: ClassVar[ArtifactSpec]
    SCHEMA_VERSION: ClassVar[int] = 1

    def to_json(self) -> dict:
        """The artifact as a JSON object (the schema version first)."""
        return {SCHEMA_KEY: self.SCHEMA_VERSION, **to_plain(self)}

    @classmethod
    def from_json(cls, data: dict) -> Self:
        """Read back what :meth:`to_json` wrote; another schema version is an error."""
        version = data.get(SCHEMA_KEY) if isinstance(data, dict) else None
        if version != cls.SCHEMA_VERSION:
            raise ArtifactError(
                f"{cls.SPEC.file} has schema version {version}, this code reads "
                f"{cls.SCHEMA_VERSION}: rerun `{cls.SPEC.hint()}`"
            )
        body = {k: v for k, v in data.items() if k != SCHEMA_KEY}
        result: Self = dataclass_from_plain(cls, body, cls.SPEC.file)
        return result

    def write(self, out_dir: str | Path) -> Path:
        """Write the artifact to its registered file in ``out_dir``, atomically and never
        through a symlink (:func:`verify.output.write_file`)."""
        from verify.output import write_file

        text = json.dumps(self.to_json(), indent=2, allow_nan=False) + "\n"
        return write_file(Path(out_dir) / self.SPEC.file, text)

    @classmethod
    def path(cls, out_dir: str | Path) -> Path:
        return Path(out_dir) / cls.SPEC.file

    @classmethod
    def read(cls, out_dir: str | Path) -> Self:
        """The artifact in ``out_dir``; :class:`ArtifactError` names the command if absent."""
        path = cls.path(out_dir)
        if not path.is_file():
            raise ArtifactError(f"`{cls.SPEC.file}` is missing: run `{cls.SPEC.hint()}`")
        try:
            data = parse_json(path.read_text(encoding="utf-8"))
        except RecursionError:
            raise MalformedArtifactError(
                f"`{cls.SPEC.file}` is unreadable (nested too deeply): rerun `{cls.SPEC.hint()}`"
            ) from None
        except (OSError, ValueError) as error:
            raise MalformedArtifactError(
                f"`{cls.SPEC.file}` is unreadable ({type(error).__name__}: {error}): "
                f"rerun `{cls.SPEC.hint()}`"
            ) from None
        try:
            return cls.from_json(data)
        except MalformedArtifactError as error:
            raise MalformedArtifactError(f"{error}: rerun `{cls.SPEC.hint()}`") from None
