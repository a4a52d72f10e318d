"""``mute-slam benchmark``: sweeps of fits (data rows x configs x seeds) on this machine or a Ray cluster,
resumable, summarised as the paper's tables."""

from mute_slam.benchmark.suite import RunSpec, Suite, load_suite

__all__ = ["RunSpec", "Suite", "load_suite"]
