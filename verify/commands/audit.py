"""``python -m verify audit --out DIR [--samples K | --all]``: check a finished campaign again.

The checks, each printed as one line, and exit 0 only when all agree (1 when something
disagrees, 2 when the store or certificate cannot be read, or the stored configuration is
one no campaign can have):

* **closed form**: the closed form (Algorithm 3, or :func:`core.robust_acc_bounds` and the
  robust kernel for a robust set: :func:`verify.campaign.rows.closed_form`) recomputed by
  the current code at every stored state equals the closed form stored with it, and every
  stored state is the one the sampler produces;
* **certificate**: the certificate rebuilt from the stored answers (their digests checked),
  judged with the rules' configuration and tolerances (not the store's), equals
  ``DIR/certificate.json`` (timing and the code versions in ``provenance`` aside), store
  digest included;
* **configuration** and **tolerances**: the stored configuration (boundary slack, the
  horizon and options of every oracle) and every stored tolerance equal those the rules give
  (:mod:`verify.certificate.recompute`: the configuration from the command-line fields, each
  tolerance from its oracle built for the set);
* **re-solve**: ``K`` stored states (drawn with ``--seed``; every stored state with
  ``--all``) re-solved by each oracle of the campaign give the stored status, inner bounds
  and outer bounds (horizon oracles) within the recomputed tolerance;
* **re-solved verdicts** (``--all`` only): every (set, oracle) verdict of the certificate --
  failures, counts, errors, the gaps ``max_gap_ub``/``max_gap_lb`` between outer and inner
  values -- rebuilt from the re-solves alone agrees with ``certificate.json``.

The row digests are unkeyed: they catch accidents, not a forger who recomputes them, whom
only a re-solve of the forged row catches (``--all`` re-solves every row); a forged
tolerance, slack or option is caught whatever is re-solved. With a signing key in the
environment (:mod:`verify.signature`) the signature of the store and the certificate is
checked first: a store or certificate changed by someone without the key fails at once,
with nothing re-solved.
"""

from __future__ import annotations

import argparse
import math
import sys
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
        "--samples",
        type=count,
        default=DEFAULT_SAMPLE,
        help=f"stored states to re-solve with each oracle (default {DEFAULT_SAMPLE})",
    )
    which.add_argument(
        "--sample", dest="samples", type=count, action=DeprecatedAlias, help=argparse.SUPPRESS
    )
    which.add_argument(
        "--all", action="store_true", help="re-solve every stored state with each oracle"
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the state draw (default 0)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


class DeprecatedAlias(argparse.Action):
    """``--sample K``, the former name of ``--samples K``: the same, with a note on stderr."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        print(f"audit: {option_string} is deprecated, use --samples", file=sys.stderr)
        setattr(namespace, self.dest, values)


def _campaign(store):
    """The stored configuration, the rules' one
    (:func:`verify.certificate.recompute.rule_config`), its samples and closed forms."""
    from verify.campaign.rows import closed_form
    from verify.certificate.recompute import rule_config
    from verify.sampling.budget import campaign_states
    from verify.store import StoreError

    config = store.config()
    if config is None:
        raise StoreError(f"{store.path}: the store has no campaign configuration")
    rules = rule_config(config, store.path)
    samples = {p.name: campaign_states(p, rules.samples, rules.seed) for p in rules.parameter_sets}
    closed = {name: closed_form(sample) for name, sample in samples.items()}
    return config, rules, samples, closed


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
    max_douter: float = 0.0
    tolerance: float = 0.0
    disagreements: list[str] = field(default_factory=list)

    def compare(self, name: str, old, new, tol: float) -> None:
        """The stored row ``old`` against the re-solve ``new`` (a :class:`Solve`)."""
        from verify.oracles import OK

        self.n += 1
        self.tolerance = max(self.tolerance, tol if math.isfinite(tol) else 0.0)
        where = f"({name}, state {new.state_index})"
        if old is None or old.status != new.status:
            self.disagreements.append(f"{where}: status {new.status!r}")
            return
        found = []
        if new.status == OK:
            dlb, dub = abs(new.lb - old.lb), abs(new.ub - old.ub)
            self.max_dlb, self.max_dub = max(self.max_dlb, dlb), max(self.max_dub, dub)
            if not (dlb <= tol and dub <= tol):
                found.append(f"|dlb| {dlb:.3g}, |dub| {dub:.3g}")
        # The outer values (horizon oracles; nan for the others), whatever the status.
        for side in ("lb_outer", "ub_outer"):
            a, b = getattr(old, side), getattr(new, side)
            if math.isnan(a) and math.isnan(b):
                continue
            d = abs(a - b)
            self.max_douter = max(self.max_douter, d if math.isfinite(d) else math.inf)
            if not d <= tol:
                found.append(f"{side} {a:.6g} stored, {b:.6g} re-solved")
        if found:
            self.disagreements.append(f"{where}: {', '.join(found)}")

    def line(self) -> str:
        bad = self.disagreements
        return (
            f"{'FAIL' if bad else 'ok'} re-solve {self.oracle}: {self.n} states, "
            f"max |dlb| {self.max_dlb:.3g}, max |dub| {self.max_dub:.3g}, max |d outer| "
            f"{self.max_douter:.3g} (tolerance <= {self.tolerance:.3g}), {len(bad)} disagree"
            + (f": {'; '.join(bad[:NAMED])}" if bad else "")
        )


def resolve(rules, samples, chosen, progress) -> dict[str, list]:
    """Re-solve the ``chosen`` states with every oracle, built from the rules' options.

    Every set gets its oracles built, chosen states or not, so that each tolerance is
    recomputed. Returns ``set -> [TaskResult, ...]`` (the first one of a set holds its
    tolerances).
    """
    from verify.campaign.progress import Progress
    from verify.campaign.tasks import oracle_entries, state_task
    from verify.campaign.worker import run_task

    bar = Progress(len(chosen), progress, desc="audit")
    results: dict[str, list] = {}
    for params in rules.parameter_sets:
        name, oracles = params.name, oracle_entries(rules, params)
        indices = [i for s, i in chosen if s == name]
        for start in range(0, len(indices), rules.chunk_size) if indices else [0]:
            chunk = indices[start : start + rules.chunk_size]
            task = state_task(f"audit:{name}#{start}", params, oracles, samples[name], chunk)
            results.setdefault(name, []).append(run_task(task))
            bar.update(len(chunk), name)
    bar.close()
    return results


def recomputed_tolerances(results: dict[str, list]) -> dict[tuple[str, str], tuple[float, str]]:
    """``(set, oracle) -> (value, justification)`` of the oracles the re-solves built."""
    return {
        (name, oracle): (value, justification)
        for name, tasks in results.items()
        for oracle, value, justification in tasks[0].tolerances
    }


def compare_resolves(rules, rows, results, tolerances) -> list[ReSolved]:
    """Each oracle's re-solves against the stored rows, within the recomputed tolerances."""
    stored = {(r.parameter_set, r.state_index, r.oracle): r for r in rows}
    checks = {o: ReSolved(o) for o in rules.oracles}
    for name, tasks in results.items():
        for solve in (s for task in tasks for s in task.solves):
            tol = tolerances.get((name, solve.oracle), (math.nan, ""))[0]
            old = stored.get((name, solve.state_index, solve.oracle))
            checks[solve.oracle].compare(name, old, solve, tol)
    return list(checks.values())


def _number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _short(value) -> str:
    return f"{value:.6g}" if _number(value) else f"{value!r:.40}"


#: Fields of a pair's verdict that the re-solves need not reproduce: solve times, and the
#: worst states (a near tie may pick another state; their numbers are the maxima compared).
UNCOMPARED = frozenset({"timing", "worst_lb", "worst_ub", "first_failure", "covered_states"})


def _verdict_differences(written, recomputed, tol: float) -> list[str]:
    """The fields of two verdicts of one pair that differ: counts and flags exactly,
    numbers by more than twice the tolerance (each side within it of the truth)."""
    out = []
    for key in sorted(set(written) | set(recomputed)):
        a, b = written.get(key), recomputed.get(key)
        if key in UNCOMPARED or a == b:
            continue
        if _number(a) and _number(b) and math.isfinite(tol) and abs(a - b) <= 2.0 * tol:
            continue
        out.append(f"{key} {_short(a)} written, {_short(b)} re-solved")
    return out


def check_resolved_verdicts(rules, sets, samples, closed, results, tolerances, written):
    """``--all``: every (set, oracle) verdict of ``certificate.json`` -- failures, counts,
    errors, the gaps ``max_gap_ub``/``max_gap_lb`` between the outer and inner values, the
    excesses -- recomputed from the re-solves alone."""
    from verify.artifacts.base import to_plain
    from verify.campaign.rows import result_rows
    from verify.certificate.aggregate import build_certificate

    rows = [
        row
        for name, tasks in results.items()
        for task in tasks
        for row in result_rows(task, samples[name], closed[name], task.task_id)
    ]
    rebuilt = build_certificate(
        rules.as_dict(),
        sets,
        rows,
        tolerances,
        {p.name: samples[p.name].counts() for p in sets},
    )
    mine = {(e.parameter_set, e.oracle): to_plain(e) for e in rebuilt.details}
    theirs = {(e.parameter_set, e.oracle): to_plain(e) for e in written.details}
    differ = [] if rebuilt.certified == written.certified else ["certified"]
    for key in sorted(set(mine) | set(theirs)):
        tol = tolerances.get(key, (math.nan, ""))[0]
        fields = _verdict_differences(theirs.get(key, {}), mine.get(key, {}), tol)
        differ += [f"({key[0]}, {key[1]}) {f}" for f in fields]
    line = f"re-solved verdicts: {len(mine)} (set, oracle) verdicts recomputed from the re-solves"
    if differ:
        return False, f"{line}, {len(differ)} field(s) differ: {'; '.join(differ[:NAMED])}"
    return True, f"{line}, gaps and errors included, agree with the certificate"


def run(args) -> int:
    from verify import signature
    from verify.artifacts.certificate import Certificate
    from verify.campaign.rows import rejoined_rows
    from verify.certificate.aggregate import build_certificate
    from verify.certificate.provenance import provenance
    from verify.certificate.recompute import check_config, check_tolerances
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
        config, rules, samples, closed = _campaign(store)
        sets = rules.parameter_sets
        rows = store.rows()
        rejoined = rejoined_rows(rows, samples, closed, store.path)
        written = Certificate.read(args.out)
        chosen = _draw(rows, len(rows) if args.all else args.samples, args.seed)
        results = resolve(rules, samples, chosen, not args.no_progress)
        tolerances = recomputed_tolerances(results)
        # The certificate of the stored answers, judged by the rules (not the store's numbers).
        rebuilt = build_certificate(
            rules.as_dict(),
            sets,
            rejoined,
            tolerances,
            {p.name: samples[p.name].counts() for p in sets},
            provenance=provenance(store.digest()),
        )
        checks = [
            check_closed_form(rows, rejoined),
            check_certificate(rebuilt, written),
            check_config(config, rules),
            check_tolerances(store.tolerances(), tolerances),
        ]
        lines = [f"{'ok' if good else 'FAIL'} {line}" for good, line in checks]
        lines += [check.line() for check in compare_resolves(rules, rows, results, tolerances)]
        if args.all:
            good, line = check_resolved_verdicts(
                rules, sets, samples, closed, results, tolerances, written
            )
            lines.append(f"{'ok' if good else 'FAIL'} {line}")
    for line in lines:
        print(f"audit: {line}")
    agree = all(line.startswith("ok") for line in lines)
    print(f"audit: {'everything agrees' if agree else 'DISAGREEMENT'} ({args.out})")
    return 0 if agree else 1
