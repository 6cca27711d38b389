"""The files the stages of ``python -m verify`` hand to each other, as typed dataclasses.

Every stage (certify, the horizon and conservativeness studies, the scenarios, bench, the
judgement of the paper's claims) writes one artifact; the report only reads them. Each
artifact is a dataclass deriving from :class:`~verify.artifacts.base.Artifact` with
``to_json``/``from_json`` and a schema version, and its file name and the command that makes
it are registered once, in :mod:`verify.artifacts.registry`.
"""
