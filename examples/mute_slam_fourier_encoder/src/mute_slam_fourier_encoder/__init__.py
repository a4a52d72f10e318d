"""Example mute-slam component plugin."""

from mute_slam_fourier_encoder.fourier_encoder import FourierEncoder

__all__ = ["FourierEncoder"]
