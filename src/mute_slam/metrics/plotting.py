"""The trajectory plot: estimated beside ground truth from above, estimated poses coloured by their error."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mute_slam.atomic import atomic_write


def top_view_axes(positions: np.ndarray) -> tuple[int, int]:
    """The two world axes along which the camera moved most (the floor plane for a hand-held sequence)."""
    spread = np.ptp(positions, axis=0)
    first, second = np.argsort(spread)[::-1][:2]
    return int(min(first, second)), int(max(first, second))


def plot_trajectory(path: str | Path, estimated: np.ndarray, ground_truth: np.ndarray, errors: np.ndarray,
                    title: str) -> None:
    """Write a PNG: ground truth (grey line) and aligned estimate (points coloured by error in cm)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a, b = top_view_axes(ground_truth)
    names = "xyz"
    fig, ax = plt.subplots(figsize=(6, 5), dpi=120)
    ax.plot(ground_truth[:, a], ground_truth[:, b], color="0.6", lw=1.5, label="ground truth")
    ax.plot(estimated[:, a], estimated[:, b], color="tab:blue", lw=0.8, alpha=0.6, label="estimated")
    points = ax.scatter(estimated[:, a], estimated[:, b], c=errors * 100, s=8, cmap="viridis", zorder=3)
    fig.colorbar(points, ax=ax, label="position error [cm]")
    ax.set_xlabel(f"{names[a]} [m]")
    ax.set_ylabel(f"{names[b]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title)
    ax.legend(loc="best")
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
