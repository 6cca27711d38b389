"""``python -m verify study NAME``: the studies, each writing one artifact.

* ``horizon``: the truncated (4) against its horizon N (SOCP oracle) -> ``horizon_study.json``;
* ``conservativeness``: the heuristics against the exact interval, on states uniform in
  ``Vc`` and on the campaign's stratified states when ``campaign.sqlite`` is there ->
  ``conservativeness.json``;
* ``outside-11``: the counterexamples of the sets violating (11), from ``certificate.json``
  and ``campaign.sqlite`` (run ``certify`` first) -> ``outside_11.json``;
* ``robustness-cost``: the share of Algorithm 3's interval the robust bounds and the
  tighten-by-E heuristic give up, per acceleration error E -> ``robustness_cost.json``;
* ``survival``: per bounds method, the largest acceleration error it survives in the Fig. 4
  loop -> ``robust_survival.json``;
* ``regions``: the curves of Fig. 1, the region grid of Fig. 3 and the robust kernel beside
  ``Vc``, for the report to draw -> ``regions.json``;
* ``drift``: the Fig. 5 held-torque drift bound against an adversarial search of
  ``drift / E``, the worst ratio per joint -> ``drift_study.json``.

Exits 2 when an input artifact is missing (the message names the command that makes it; ``--out``
is then not created).
"""

from __future__ import annotations

import sys

#: The studies, as ``study`` takes them.
CHOICES = (
    "horizon",
    "conservativeness",
    "outside-11",
    "robustness-cost",
    "survival",
    "regions",
    "drift",
)


#: No store to keep consistent: a signal ends the command at once (:mod:`verify.interrupt`).
STOPS_AT_ONCE = True
#: ``--out`` is checked first and created only to write the artifact: a study whose input is
#: missing creates nothing.
MAKES_OUT_DIR = True


def add_arguments(parser) -> None:
    parser.add_argument("study", choices=CHOICES, help="which study to run")
    parser.add_argument("--quick", action="store_true", help="fewer horizons or states")


def run(args) -> int:
    from verify.artifacts import registry
    from verify.artifacts.base import Artifact, ArtifactError
    from verify.output import check_out_dir, make_out_dir

    check_out_dir(args.out)
    try:
        if args.study == "horizon":
            from verify.studies.horizon import run_horizon_study

            study = run_horizon_study(quick=args.quick)
            artifact: Artifact = study
            summary = f"{len(study.sets)} sets in {study.seconds:.1f} s"
        elif args.study == "conservativeness":
            from verify.studies.conservativeness import run_conservativeness_study

            compared = run_conservativeness_study(args.quick, args.out / registry.STORE.file)
            artifact = compared
            summary = f"{compared.samples} states per set, sources: {', '.join(compared.sources)}"
        elif args.study == "robustness-cost":
            from verify.studies.robustness_cost import format_cost, run_robustness_cost_study

            cost = run_robustness_cost_study(args.quick)
            artifact = cost
            print(format_cost(cost))
            summary = f"{len(cost.errors)} errors on {cost.n_states} states"
        elif args.study == "survival":
            from verify.studies.survival import format_survival, run_survival_study

            survival = run_survival_study(args.quick)
            artifact = survival
            print(format_survival(survival))
            summary = f"{len(survival.methods)} methods in {survival.seconds:.0f} s"
        elif args.study == "regions":
            from verify.studies.regions import run_regions_study

            regions = run_regions_study()
            artifact = regions
            summary = f"{len(regions.regions.q)} x {len(regions.regions.dq)} grid"
        elif args.study == "drift":
            from verify.studies.drift import format_drift_study, run_drift_study

            drift = run_drift_study(args.quick)
            artifact = drift
            print(format_drift_study(drift))
            summary = f"worst drift / E {drift.worst_ratio:.3f} in {drift.seconds:.0f} s"
        else:
            from verify.artifacts.certificate import Certificate
            from verify.studies.outside_11 import run_outside_11_study

            store = args.out / registry.STORE.file
            if not store.is_file():
                raise ArtifactError(
                    f"`{registry.STORE.file}` is missing: run `{registry.STORE.hint()}`"
                )
            outside = run_outside_11_study(Certificate.read(args.out), store)
            artifact = outside
            summary = (
                ", ".join(
                    f"{s.name}: {len(s.unsavable)} unsavable, {len(s.excess)} solved"
                    for s in outside.sets
                )
                or "no set violates (11)"
            )
    except ArtifactError as error:
        print(f"study {args.study}: error: {error}", file=sys.stderr)
        return 2
    path = artifact.write(make_out_dir(args.out))
    print(f"study {args.study}: {summary}; wrote {path}")
    return 0
