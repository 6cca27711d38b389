"""Hypothesis against the configuration loader and the argument parser (``ci`` profile:
derandomised). Whatever the file or the command line, nothing escapes but the clear error:
exit 2, one line on stderr, no traceback, nothing created.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.verify.conftest import FIG3_TOML
from verify import cli
from verify.campaign.rows import closed_form
from verify.sampling.strata import sample_states
from verify.sets.config_file import load_parameter_sets
from verify.sets.definition import FIELDS, ConfigError

pytestmark = pytest.mark.slow

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=1e-3, max_value=1e3),
    st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e300, 1e200, -1e200, 1e-6, 0.1, 2.0, 10.0]),
    st.integers(min_value=-(2**70), max_value=2**70),
)
values = st.one_of(numbers, st.text(max_size=8), st.booleans(), st.lists(numbers, max_size=2))


def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value).replace("inf", "inf")
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    return str(value)


tables = st.lists(
    st.dictionaries(st.sampled_from([*FIELDS, "extra"]), values, max_size=8),
    min_size=0,
    max_size=3,
)


def toml_document(sets: list[dict]) -> str:
    lines = []
    for table in sets:
        lines.append("[[parameter_sets]]")
        lines.extend(f"{key} = {toml_value(value)}" for key, value in table.items())
    return "\n".join(lines) + "\n"


# Complete tables (every field present) reach the numerical checks more often.
complete_tables = st.lists(
    st.fixed_dictionaries({f: numbers for f in FIELDS[1:]}).map(lambda d: {"name": "s", **d}),
    min_size=1,
    max_size=1,
)
# Well-formed sets over 40 orders of magnitude: the loader must accept them or say which
# derived quantity leaves double precision.
magnitudes = st.builds(lambda m, e: m * 10.0**e, st.floats(1.0, 10.0), st.integers(-20, 20))
scaled_tables = st.builds(
    lambda a, b, dq, ddq, dt: [
        {"name": "s", "q_min": -a, "q_max": b, "dq_max": dq, "ddq_max": ddq, "dt": dt}
    ],
    magnitudes,
    magnitudes,
    magnitudes,
    magnitudes,
    magnitudes,
)
documents = st.one_of(
    st.binary(max_size=200).map(lambda b: ("bytes", b)),
    st.text(max_size=200).map(lambda t: ("text", t)),
    st.one_of(tables, complete_tables, scaled_tables).map(lambda t: ("text", toml_document(t))),
)


def write(directory: Path, document) -> Path:
    path = directory / "config.toml"
    kind, content = document
    if kind == "bytes":
        path.write_bytes(content)
    else:
        path.write_bytes(content.encode("utf-8", "surrogatepass"))
    return path


@given(documents)
def test_loader_returns_usable_sets_or_one_clear_error(document):
    with tempfile.TemporaryDirectory() as directory:
        path = write(Path(directory), document)
        try:
            sets = load_parameter_sets(path)
        except ConfigError as error:
            message = str(error)
            assert message.startswith(str(path)) and "\n" not in message
            return
    for params in sets:  # what the loader accepts, the campaign can sample and bound
        sample = sample_states(params, 4, 0)
        cf = closed_form(sample)
        assert np.isfinite(cf.lb).all() and np.isfinite(cf.ub).all() and (cf.lb <= cf.ub).all()


def run_main(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def assert_clean_error(code: int, err: str, out_dir: Path) -> None:
    assert code == 2
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert not out_dir.exists()


@given(documents)
def test_certify_with_any_config_creates_nothing_on_error(document):
    with tempfile.TemporaryDirectory() as directory:
        path = write(Path(directory), document)
        out_dir = Path(directory) / "out"
        # An unknown oracle makes even a valid configuration stop before anything is written.
        argv = ["certify", "--config", str(path), "--out", str(out_dir), "--oracles", "nope"]
        code, _, err = run_main(argv)
        assert_clean_error(code, err, out_dir)


OPTIONS = [
    "--samples",
    "--seed",
    "--workers",
    "--chunk-size",
    "--resume",
    "--executor",
    "--scheduler",
    "--oracles",
    "--quick",
    "--no-progress",
    "--config",
    "--samples",
    "--out",
    "--bogus",
    "-x",
]
tokens = st.one_of(
    st.sampled_from(OPTIONS),
    st.integers(min_value=-3, max_value=3).map(str),
    st.sampled_from(["local", "dask", "0", "1e3", "", "-", "--"]),
    st.text(max_size=6),
)


@given(st.sampled_from(["certify", "audit"]), st.lists(tokens, max_size=6))
def test_any_command_line_is_refused_in_one_line(command, middle):
    with tempfile.TemporaryDirectory() as directory:
        config = Path(directory) / "fig3.toml"
        config.write_text(FIG3_TOML)
        out_dir = Path(directory) / "out"
        # The fixed options last (argparse keeps the last value), so that no campaign runs:
        # certify stops at the unknown oracle, audit at the missing store.
        tail = ["--out", str(out_dir)]
        if command == "certify":
            tail += ["--oracles", "nope"]
        argv = (
            [command, "--config", str(config), *middle, *tail]
            if command == "certify"
            else [
                command,
                *middle,
                *tail,
            ]
        )
        code, out, err = run_main(argv)
        if code == 0:  # only --help succeeds
            assert "usage:" in out and err == ""
            return
        assert_clean_error(code, err, out_dir)
