"""Evaluation metrics as the field computes them."""

from mute_slam.metrics.ate import (
    AlignedError,
    TooFewPairs,
    absolute_trajectory_error,
    align_trajectories,
    associate,
    paired_ate,
    trajectory_files_error,
)

__all__ = ["AlignedError", "TooFewPairs", "absolute_trajectory_error", "align_trajectories", "associate", "paired_ate",
           "trajectory_files_error"]
