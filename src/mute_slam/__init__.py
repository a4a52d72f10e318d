"""mute-slam: MUTE-SLAM (multi-map tri-plane hash-encoded neural RGB-D SLAM) on PyTorch Lightning."""

from mute_slam.runtime import configure_cpu

__version__ = "0.1.0"

# Denormal floats from the rendering transmittance slow every later op by about 2x on CPU; the flush is
# per thread and only reaches OpenMP workers created afterwards, so it happens at import, first thing.
configure_cpu()

__all__ = ["__version__", "configure_cpu"]
