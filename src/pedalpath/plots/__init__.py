"""Figures (matplotlib).  Computing is elsewhere; these take result objects.

Every figure is saved as PNG and SVG through :func:`save_figure`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")


def save_figure(fig: Any, folder: str | os.PathLike[str], stem: str, dpi: int = 120) -> list[Path]:
    """Save ``fig`` as ``folder/stem.png`` and ``folder/stem.svg``; close it; return the paths."""
    import matplotlib.pyplot as plt

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{stem}.png", out / f"{stem}.svg"]
    fig.savefig(paths[0], dpi=dpi, bbox_inches="tight")
    fig.savefig(paths[1], bbox_inches="tight")
    plt.close(fig)
    return paths
