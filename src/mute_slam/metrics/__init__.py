"""Evaluation metrics as the field computes them."""

from mute_slam.metrics.ate import (
    AlignedError,
    absolute_trajectory_error,
    align_trajectories,
    associate,
    trajectory_files_error,
)

__all__ = ["AlignedError", "absolute_trajectory_error", "align_trajectories", "associate", "trajectory_files_error"]
