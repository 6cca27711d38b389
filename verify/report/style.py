"""One look for every figure: a colour per method, kept the same throughout the report."""

from __future__ import annotations

import io

import matplotlib.pyplot as plt

from verify.output import write_file

#: Each method's colour: naive variants in warm tones, viability variants in cool ones.
METHOD_COLORS = {
    "naive": "#d62728",
    "naive_x2": "#ff7f0e",
    "naive_x5": "#e377c2",
    "naive_x20": "#8c564b",
    "viability": "#1f77b4",
    "viability_x2": "#17becf",
    "viability_x5": "#2ca02c",
    "viability_x20": "#9467bd",
    "viability_settle": "#e6550d",
    "braking": "#7f7f7f",
    "decre": "#000000",
    "tightened_viability": "#e7ba52",
    "robust_viability": "#a50f15",
    "robust_viability_x2": "#54278f",
}

LIMIT_STYLE = {"color": "black", "linestyle": "--", "linewidth": 1.0}


def method_color(method: str) -> str:
    """Colour of ``method``; unknown methods get a neutral grey."""
    return METHOD_COLORS.get(method, "#bcbd22")


def new_figure(width: float = 7.0, height: float = 4.5, **kwargs):
    """A figure with the report's default size and layout."""
    return plt.subplots(figsize=(width, height), layout="constrained", **kwargs)


def save(fig, path) -> None:
    """Write ``fig`` as PNG (:func:`verify.output.write_file`: never through a
    symlink) and release it."""
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=120)
    finally:
        plt.close(fig)
    write_file(path, buffer.getvalue())
