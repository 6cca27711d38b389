"""``python -m verify certify``: certify Algorithm 3 against the numerical oracles.

Writes ``DIR/campaign.sqlite`` and ``DIR/certificate.json`` (see ``docs/design.md``), prints the
summary table and exits 0 when certified, 1 when not, 2 on a usage, configuration, store,
output-directory or executor error (one line; ``DIR`` is not created when the options or the
configuration are invalid, and a directory in use by another run is refused), 130 when
interrupted (Ctrl-C or SIGTERM, :mod:`verify.interrupt`: finished tasks are committed first,
and ``--resume`` continues). A directory that holds a campaign is never replaced silently:
``--resume`` continues it, ``--force`` replaces it, and without either the run is refused
(exit 2); ``--resume`` on a directory without a store is refused too. With a signing key in
the environment (:mod:`verify.signature`) it signs the store and the certificate, and
``--resume`` refuses a store the key does not vouch for.
``--quick`` only lowers the number of states per set (same code path): too few for any pair
to pass (``verify.artifacts.certificate.MIN_COMPARED``), so a quick run is never certified. The
first line printed states how many states each set gets and why (:mod:`verify.sampling.budget`).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from verify import interrupt
from verify.commands.options import INTERRUPTED, count, seed

#: ``--samples`` of the default run and of --quick (``docs/results.md`` has the measured run
#: times; :mod:`verify.sampling.budget` the states per set it gives).
DEFAULT_SAMPLES = 200
QUICK_SAMPLES = 6
#: ``--out`` is created by the campaign, after the configuration is validated.
MAKES_OUT_DIR = True


def add_arguments(parser) -> None:
    from verify.sets import robot as robot_sets

    parser.add_argument(
        "--config",
        type=Path,
        default=None,
        help="TOML file of [[parameter_sets]] tables (default: the built-in sets)",
    )
    robot_sets.add_arguments(parser)
    parser.add_argument(
        "--samples",
        type=count,
        default=None,
        help="states per parameter set up to 20; beyond, a nominal set gets N, a robust set "
        "N / 2, a velocity set N / 10, a jerk set N x 10 / N*, each at least 20 (the first "
        f"line printed says what each set gets; default {DEFAULT_SAMPLES}, {QUICK_SAMPLES} "
        "with --quick)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="sampler seed (default 0)")
    parser.add_argument(
        "--workers",
        type=count,
        default=None,
        help="worker processes: the local pool, or the local dask cluster of --executor dask "
        f"without --scheduler (default os.cpu_count() = {os.cpu_count()})",
    )
    replace = parser.add_mutually_exclusive_group()
    replace.add_argument(
        "--resume",
        action="store_true",
        help="continue the campaign in --out (same configuration required)",
    )
    replace.add_argument(
        "--force",
        action="store_true",
        help="replace the campaign in --out (its store, certificate and signature)",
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
    from verify.sets.config_file import default_parameter_sets, load_parameter_sets
    from verify.sets.definition import ConfigError
    from verify.sets.robot import from_args

    if args.config and (args.urdf or args.robot):
        raise ConfigError("--config: not with --urdf or --robot (give one source of sets)")
    sets = from_args(args, lambda note: print(f"certify: {note}", file=sys.stderr))
    if sets is None:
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


def check_campaign_dir(out: Path, resume: bool, force: bool) -> None:
    """Refuse to replace a campaign silently or to resume one that is not there.

    ``out`` holds a campaign when its store, certificate or signature is there: a fresh run
    needs ``--force`` to replace it, and ``--resume`` needs the store. A symlink or a
    non-regular file at any of them (the store's journals and the lock included) is refused.

    Raises:
        verify.output.OutputError: the message names the directory and the flag to pass, or
            the file to remove.
    """
    from verify.artifacts.registry import CERTIFICATE, SIGNATURE, STORE
    from verify.output import LOCK_NAME, OutputError, check_target
    from verify.store import STORE_SUFFIXES

    files = [STORE.file, CERTIFICATE.file, SIGNATURE.file]
    journals = [STORE.file + suffix for suffix in STORE_SUFFIXES]
    for name in (*files, *journals, LOCK_NAME):  # never written through, even by SQLite
        if name != STORE.file or (out / name).is_symlink():  # else verify.store checks it
            check_target(out / name)
    present = [name for name in files if os.path.lexists(out / name)]
    if resume and STORE.file not in present:
        raise OutputError(
            f"--resume: {out} holds no campaign ({STORE.file} is missing); "
            "run without --resume to start one"
        )
    if present and not (resume or force):
        raise OutputError(
            f"{out} already holds a campaign ({', '.join(present)}); pass --resume to continue "
            "it or --force to replace it"
        )


def run(args) -> int:
    from verify.artifacts.registry import SIGNATURE, STORE
    from verify.campaign import run_campaign
    from verify.certificate.summary import format_summary
    from verify.executors import make_executor
    from verify.output import check_out_dir
    from verify.sampling.budget import describe_states
    from verify.signature import load_key

    config = build_config(args)
    key = load_key()
    check_out_dir(args.out)
    check_campaign_dir(args.out, args.resume, args.force)
    executor = make_executor(args.executor, args.workers, args.scheduler)
    print(
        f"certify: {describe_states(config.parameter_sets, config.samples)}; "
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
        store = args.out / STORE.file
        print(
            f"certify: interrupted; finished tasks are in {store}, rerun with --resume (and "
            "the same options) to continue"
            if store.is_file()
            else "certify: interrupted before the campaign store was created; nothing to resume",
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
