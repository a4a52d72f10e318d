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


def trajectory_figure(estimated: np.ndarray, ground_truth: np.ndarray | None = None,
                      errors: np.ndarray | None = None, title: str | None = None, size: float = 5.0,
                      loops: list[tuple[np.ndarray, np.ndarray]] = ()):
    """A matplotlib figure of camera positions (N, 3) from above: ground truth as a grey line (rows that
    are not finite left out), the estimate in blue, its points coloured by ``errors`` (m) when given, and
    ``loops`` (pairs of estimated positions joined by a loop edge) in magenta."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    known = np.zeros(0, bool) if ground_truth is None else np.isfinite(ground_truth).all(1)
    a, b = top_view_axes(ground_truth[known] if known.sum() >= 2 else estimated)
    names = "xyz"
    fig, ax = plt.subplots(figsize=(size * 1.2 if errors is not None else size, size), dpi=100)
    if known.any():
        ax.plot(ground_truth[known, a], ground_truth[known, b], color="0.6", lw=1.5, label="ground truth")
    ax.plot(estimated[:, a], estimated[:, b], color="tab:blue", lw=0.8, alpha=0.6, label="estimated")
    for n, (start, end) in enumerate(loops):
        ax.plot([start[a], end[a]], [start[b], end[b]], color="m", lw=1.0, label="loop edges" if n == 0 else None)
    if errors is not None:
        points = ax.scatter(estimated[:, a], estimated[:, b], c=errors * 100, s=8, cmap="viridis", zorder=3)
        fig.colorbar(points, ax=ax, label="position error [cm]")
    ax.set_xlabel(f"{names[a]} [m]")
    ax.set_ylabel(f"{names[b]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def plot_trajectory(path: str | Path, estimated: np.ndarray, ground_truth: np.ndarray, errors: np.ndarray,
                    title: str) -> None:
    """Write the :func:`trajectory_figure` of an aligned estimate and its errors as a PNG."""
    import matplotlib.pyplot as plt

    fig = trajectory_figure(estimated, ground_truth, errors, title)
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
