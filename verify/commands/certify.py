"""``python -m verify certify``: certify Algorithm 3 against the numerical oracles.

Writes ``DIR/campaign.sqlite`` and ``DIR/certificate.json`` (see ``docs/design.md``), prints the
summary table and exits 0 when certified, 1 when not, 2 on a usage, configuration, store,
output-directory or executor error (one line; ``DIR`` is not created when the options or the
configuration are invalid, and a directory in use by another run is refused), 130 when
interrupted (Ctrl-C or SIGTERM, :mod:`verify.interrupt`: finished tasks are committed first,
and ``--resume`` continues). With a signing key in the environment (:mod:`verify.signature`)
it signs the store and the certificate, and ``--resume`` refuses a store the key does not
vouch for.
``--quick`` only lowers the number of states per set (same code path).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from verify import interrupt
from verify.commands.options import INTERRUPTED, count, seed

#: States per parameter set of the default run and of --quick (``docs/results.md`` has the
#: measured run times).
DEFAULT_SAMPLES = 200
QUICK_SAMPLES = 12
#: ``--out`` is created by the campaign, after the configuration is validated.
MAKES_OUT_DIR = True


def add_arguments(parser) -> None:
    parser.add_argument(
        "--config",
        type=Path,
        default=None,
        help="TOML file of [[parameter_sets]] tables (default: the built-in sets)",
    )
    parser.add_argument(
        "--samples",
        type=count,
        default=None,
        help=f"states per parameter set (default {DEFAULT_SAMPLES}, {QUICK_SAMPLES} with --quick)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="sampler seed (default 0)")
    parser.add_argument(
        "--workers",
        type=count,
        default=None,
        help="worker processes: the local pool, or the local dask cluster of --executor dask "
        f"without --scheduler (default os.cpu_count() = {os.cpu_count()})",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the campaign in --out (same configuration required)",
    )
    parser.add_argument(
        "--executor", choices=("local", "dask"), default="local", help="where tasks run"
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        help="dask scheduler address, e.g. tcp://host:8786 (with --executor dask; "
        "without it a local cluster is started)",
    )
    parser.add_argument(
        "--oracles",
        default=None,
        help="comma-separated oracle names (default: ipopt,socp,dense)",
    )
    parser.add_argument(
        "--chunk-size", type=count, default=None, help="states per task (default 20)"
    )
    parser.add_argument("--quick", action="store_true", help="few states per set, for smoke tests")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def build_config(args):
    """The :class:`~verify.campaign.CampaignConfig` of the command line."""
    from verify.campaign import DEFAULT_CHUNK_SIZE, DEFAULT_ORACLES, CampaignConfig
    from verify.oracles import ORACLES
    from verify.parameter_set import ConfigError
    from verify.parameter_sets import default_parameter_sets, load_parameter_sets

    sets = load_parameter_sets(args.config) if args.config else default_parameter_sets()
    samples = args.samples
    if samples is None:
        samples = QUICK_SAMPLES if args.quick else DEFAULT_SAMPLES
    oracles = DEFAULT_ORACLES
    if args.oracles:
        oracles = tuple(name.strip() for name in args.oracles.split(",") if name.strip())
    unknown = [name for name in oracles if name not in ORACLES]
    if unknown:
        raise ConfigError(f"--oracles: unknown oracle(s) {unknown}; available: {list(ORACLES)}")
    try:
        return CampaignConfig(
            parameter_sets=tuple(sets),
            samples=samples,
            seed=args.seed,
            oracles=oracles,
            chunk_size=DEFAULT_CHUNK_SIZE if args.chunk_size is None else args.chunk_size,
        )
    except ConfigError as error:  # a set's horizon: name the file it came from
        raise ConfigError(f"{args.config}: {error}" if args.config else str(error)) from None


def run(args) -> int:
    from verify.artifacts.registry import SIGNATURE
    from verify.campaign import run_campaign
    from verify.certificate.summary import format_summary
    from verify.executors import make_executor
    from verify.output import check_out_dir
    from verify.signature import load_key

    config = build_config(args)
    key = load_key()
    check_out_dir(args.out)
    executor = make_executor(args.executor, args.workers, args.scheduler)
    print(
        f"certify: {len(config.parameter_sets)} parameter sets x {config.samples} states, "
        f"oracles {', '.join(config.oracles)}, seed {config.seed}, {executor.describe()}"
        + (", resuming" if args.resume else ""),
        file=sys.stderr,
    )
    try:
        with executor:
            outcome = run_campaign(
                config,
                args.out,
                executor=executor,
                resume=args.resume,
                progress=not args.no_progress,
                log=lambda message: print(f"certify: {message}", file=sys.stderr),
                key=key,
            )
    except BaseException as error:
        if not (isinstance(error, KeyboardInterrupt) or interrupt.received()):
            raise
        print(
            f"certify: interrupted; finished tasks are in {args.out}/campaign.sqlite, "
            "rerun with --resume (and the same options) to continue",
            file=sys.stderr,
        )
        return INTERRUPTED
    print(format_summary(outcome.certificate))
    if key is not None:
        print(f"signed {outcome.certificate_path.parent / SIGNATURE.file} (HMAC-SHA256)")
    print(
        f"wrote {outcome.certificate_path} and {outcome.store_path} "
        f"({outcome.tasks_total} tasks, {outcome.tasks_skipped} resumed, "
        f"{outcome.wall_time:.1f} s)"
    )
    return 0 if outcome.certificate.certified else 1
