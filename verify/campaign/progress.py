"""The campaign's progress bar: tqdm on stderr, counting states, silent off a terminal."""

from __future__ import annotations

import sys


class Progress:
    """tqdm on stderr (disabled when stderr is not a terminal), counting states."""

    def __init__(self, total: int, enabled: bool, desc: str = "certify") -> None:
        self.bar = None
        if enabled and total:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total,
                unit="state",
                file=sys.stderr,
                disable=not sys.stderr.isatty(),
                desc=desc,
                dynamic_ncols=True,
            )

    def update(self, n: int, label: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(label, refresh=False)
            self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
