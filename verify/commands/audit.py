"""``python -m verify audit --out DIR [--sample K]``: check a finished campaign independently.

Three checks, each printed as one line, and exit 0 only when all agree (1 when something
disagrees, 2 when the store or certificate cannot be read):

* **closed form**: the closed form (Algorithm 3, or :func:`core.robust_acc_bounds` and the
  robust kernel for a robust set: :func:`verify.campaign.rows.closed_form`) recomputed by
  the current code at every stored state equals the closed form stored with it, and every
  stored state is the one the sampler produces;
* **certificate**: the certificate rebuilt from the store (its rows' digests checked) equals
  ``DIR/certificate.json`` (timing and the code versions in ``provenance`` aside), store
  digest included;
* **re-solve**: ``K`` stored states (drawn with ``--seed``; every stored state with
  ``--all``) re-solved by each oracle of the campaign give the stored status and, when
  solved, bounds within the oracle's tolerance.

The row digests are unkeyed: they catch accidents, not a forger who recomputes them, whom
only a re-solve of the forged row catches (``--all`` re-solves every row). With a signing key
in the environment (:mod:`verify.signature`) the signature of the store and the certificate
is checked first: a store or certificate changed by someone without the key fails at once,
with nothing re-solved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from verify.commands.options import count, seed

#: ``--out`` must already hold a campaign: audit creates nothing.
MAKES_OUT_DIR = True
DEFAULT_SAMPLE = 20
#: Rows named in a disagreement line before it abbreviates.
NAMED = 3


def add_arguments(parser) -> None:
    which = parser.add_mutually_exclusive_group()
    which.add_argument(
        "--sample",
        type=count,
        default=DEFAULT_SAMPLE,
        help=f"stored states to re-solve with each oracle (default {DEFAULT_SAMPLE})",
    )
    which.add_argument(
        "--all", action="store_true", help="re-solve every stored state with each oracle"
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the state draw (default 0)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _campaign(store):
    """Parameter sets, samples and closed forms of the stored configuration."""
    from verify.campaign.rows import closed_form
    from verify.parameter_set import ConfigError
    from verify.parameter_sets import parse_parameter_sets
    from verify.states import campaign_states
    from verify.store import StoreError

    config = store.config()
    if config is None:
        raise StoreError(f"{store.path}: the store has no campaign configuration")
    try:
        sets = parse_parameter_sets({"parameter_sets": config["parameter_sets"]}, store.path)
        samples = {p.name: campaign_states(p, config["samples"], config["seed"]) for p in sets}
    except (KeyError, TypeError, ConfigError) as error:
        raise StoreError(f"{store.path}: unreadable campaign configuration ({error})") from None
    closed = {name: closed_form(sample) for name, sample in samples.items()}
    return config, sets, samples, closed


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def check_closed_form(stored, rejoined) -> tuple[bool, str]:
    """Stored closed form against the current code's, row by row."""
    fields = ("cf_lb", "cf_ub", "viable", "repaired", "margin", "err_lb", "err_ub")
    differ = [
        s
        for s, r in zip(stored, rejoined, strict=True)
        if not all(_same(float(getattr(s, f)), float(getattr(r, f))) for f in fields)
    ]
    named = ", ".join(f"({r.parameter_set}, state {r.state_index}, {r.oracle})" for r in differ)
    line = f"closed form: {len(stored)} rows recomputed, {len(differ)} differ"
    return not differ, line + (f": {named[:200]}" if differ else "")


def _comparable(certificate) -> dict:
    data = certificate.without_timing()
    data["provenance"] = {"store_digest": data.get("provenance", {}).get("store_digest")}
    return data


def check_certificate(rebuilt, written) -> tuple[bool, str]:
    """The certificate rebuilt from the store against ``certificate.json``."""
    a, b = _comparable(rebuilt), _comparable(written)
    differ = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    if differ:
        return False, f"certificate: differs from the store in {', '.join(differ)}"
    return True, f"certificate: matches the store (digest {a['provenance']['store_digest'][:12]})"


def _draw(rows, k: int, rng_seed: int) -> list[tuple[str, int]]:
    states = sorted({(r.parameter_set, r.state_index) for r in rows})
    if len(states) <= k:
        return states
    chosen = np.random.default_rng(rng_seed).choice(len(states), size=k, replace=False)
    return [states[i] for i in sorted(chosen)]


@dataclass
class ReSolved:
    """One oracle's re-solves: how many, the largest differences, the disagreements."""

    oracle: str
    n: int = 0
    max_dlb: float = 0.0
    max_dub: float = 0.0
    tolerance: float = 0.0
    disagreements: list[str] = field(default_factory=list)

    def line(self) -> str:
        bad = self.disagreements
        return (
            f"{'FAIL' if bad else 'ok'} re-solve {self.oracle}: {self.n} states, "
            f"max |dlb| {self.max_dlb:.3g}, max |dub| {self.max_dub:.3g} "
            f"(tolerance <= {self.tolerance:.3g}), {len(bad)} disagree"
            + (f": {'; '.join(bad[:NAMED])}" if bad else "")
        )


def resolve(config, sets, samples, rows, tolerances, k, rng_seed, progress) -> list[ReSolved]:
    """Re-solve ``k`` stored states (drawn with ``rng_seed``) with every oracle."""
    from verify.campaign.progress import Progress
    from verify.campaign.tasks import Task
    from verify.campaign.worker import run_task
    from verify.oracles import OK

    by_name = {p.name: p for p in sets}
    stored = {(r.parameter_set, r.state_index, r.oracle): r for r in rows}
    chosen = _draw(rows, k, rng_seed)
    oracles = list(config["oracles"])
    checks = {o: ReSolved(o) for o in oracles}
    bar = Progress(len(chosen), progress, desc="audit")
    for name, i in chosen:
        options = config["oracle_options"][name]
        task = Task(
            f"audit:{name}#{i}",
            by_name[name],
            tuple((o, tuple(sorted(options[o].items()))) for o in oracles),
            (i,),
            (float(samples[name].q[i]),),
            (float(samples[name].dq[i]),),
            ddq_prev=None
            if samples[name].ddq_prev is None
            else (float(samples[name].ddq_prev[i]),),
        )
        for solve in run_task(task).solves:
            check = checks[solve.oracle]
            check.n += 1
            old = stored.get((name, i, solve.oracle))
            tol = tolerances.get((name, solve.oracle), (math.nan, ""))[0]
            tol = tol if math.isfinite(tol) else 0.0
            check.tolerance = max(check.tolerance, tol)
            if old is None or old.status != solve.status:
                check.disagreements.append(f"({name}, state {i}): status {solve.status!r}")
                continue
            if solve.status == OK:
                dlb, dub = abs(solve.lb - old.lb), abs(solve.ub - old.ub)
                check.max_dlb, check.max_dub = max(check.max_dlb, dlb), max(check.max_dub, dub)
                if not (dlb <= tol and dub <= tol):
                    check.disagreements.append(
                        f"({name}, state {i}): |dlb| {dlb:.3g}, |dub| {dub:.3g}"
                    )
        bar.update(1, name)
    bar.close()
    return list(checks.values())


def run(args) -> int:
    from verify import signature
    from verify.artifacts.certificate import Certificate
    from verify.campaign.rows import rejoined_rows
    from verify.campaign.runner import certificate_from_store
    from verify.output import OutputError, OutputLock
    from verify.signature import load_key
    from verify.store import STORE_NAME, CampaignStore

    path = args.out / STORE_NAME
    if not path.is_file():
        raise OutputError(f"{path}: no campaign store to audit; run `python -m verify certify`")
    key = load_key()
    with OutputLock(args.out, "audit"), CampaignStore(path) as store:
        if key is not None:  # a forged store fails here, before anything is re-solved
            verdict = signature.check(args.out, key, store.digest(), finished=True)
            print(f"audit: {'ok' if verdict.ok else 'FAIL'} {verdict.line}")
            if not verdict.ok:
                print(f"audit: DISAGREEMENT ({args.out}; nothing re-solved)")
                return 1
        config, sets, samples, closed = _campaign(store)
        rows = store.rows()
        rejoined = rejoined_rows(rows, samples, closed, store.path)
        written = Certificate.read(args.out)
        checks = [
            check_closed_form(rows, rejoined),
            check_certificate(certificate_from_store(store, sets, samples, closed), written),
        ]
        lines = [f"{'ok' if good else 'FAIL'} {line}" for good, line in checks]
        resolved = resolve(
            config,
            sets,
            samples,
            rows,
            store.tolerances(),
            len(rows) if args.all else args.sample,
            args.seed,
            not args.no_progress,
        )
        lines += [check.line() for check in resolved]
    for line in lines:
        print(f"audit: {line}")
    agree = all(line.startswith("ok") for line in lines)
    print(f"audit: {'everything agrees' if agree else 'DISAGREEMENT'} ({args.out})")
    return 0 if agree else 1
