"""``python -m verify report``: render the artifacts in ``--out`` as ``index.html`` and
``report.md`` (with the figures in ``figures/``), then open it in headless Chromium.

The report reads the artifacts the stages wrote and computes nothing a stage computes; a
section whose artifact is missing names the command that makes it. The browser check
(:mod:`verify.report.browser`) loads ``index.html`` as a reader would, checks that every
image loads and that the console shows no error, and writes ``report.png``; without a
``chromium`` on ``PATH`` it is skipped with a note (``make`` installs one).

Exits 1 when a section could not be built or the browser check fails, 2 (one line on stderr,
after the report of the rest is written) when an artifact is there but malformed (not JSON, a
number no float holds, a wrong type) or when ``--out`` holds none of the artifacts (nothing is
written; the message names them and the commands that make them), 0 otherwise (some missing
artifacts are listed, not fatal).
"""

from __future__ import annotations

import sys

#: ``report`` only reads: ``--out`` must already hold artifacts, it is never created.
MAKES_OUT_DIR = True


def add_arguments(parser) -> None:
    parser.add_argument(
        "--no-browser", action="store_true", help="do not open the report in headless Chromium"
    )


def run(args) -> int:
    from verify.artifacts import registry
    from verify.commands.options import USAGE_ERROR, one_line
    from verify.output import check_inputs
    from verify.report.browser import BrowserError, check_in_browser, find_chromium
    from verify.report.build import build_report
    from verify.report.files import record
    from verify.report.inputs import ARTIFACTS

    check_inputs(args.out, [cls.SPEC for cls in ARTIFACTS.values()], "the report")
    result = build_report(args.out, log=lambda message: print(message, file=sys.stderr))
    for file, problem in result.problems.items():
        print(f"{file}: {problem}")
    for name, error in result.errors.items():
        print(f"section {name!r} failed: {error}")
    print(
        f"wrote {result.html} and {result.markdown} ({len(result.figures)} figures) "
        f"in {result.seconds:.1f} s"
    )
    if result.malformed:  # the report shows the rest; the malformed file is an error
        first = result.malformed[0]
        more = f" (and {len(result.malformed) - 1} more)" if len(result.malformed) > 1 else ""
        print(f"report: error: {one_line(result.problems[first])}{more}", file=sys.stderr)
        return USAGE_ERROR
    failed = bool(result.errors)
    if args.no_browser:
        return 1 if failed else 0
    if find_chromium() is None:
        print("browser check skipped: no chromium on PATH")
        return 1 if failed else 0
    try:
        check = check_in_browser(result.html, args.out / registry.REPORT_SCREENSHOT.file)
    except BrowserError as error:
        print(f"browser check failed: {error}")
        return 1
    record(args.out, check.screenshots)
    print(f"browser: {check.describe()}; wrote {', '.join(map(str, check.screenshots))}")
    return 1 if failed or not check.ok else 0
