"""Start-up CPU settings: denormals are flushed, Adam on CPU uses the fused step."""

from __future__ import annotations

import torch

import mute_slam  # noqa: F401 - importing the package configures the CPU
from mute_slam.runtime import make_adam


def test_denormals_are_flushed_after_import():
    tiny = torch.tensor([1e-30], dtype=torch.float32) * torch.tensor([1e-10], dtype=torch.float32)
    assert float(tiny) == 0.0  # 1e-40 is a float32 denormal


def test_adam_is_fused_on_cpu_and_accepts_groups():
    a, b = torch.nn.Parameter(torch.zeros(3)), torch.nn.Parameter(torch.zeros(2))
    opt = make_adam([{"params": [a], "lr": 1e-3}, {"params": [b], "lr": 1e-2}])
    assert opt.defaults["fused"] is True
    a.grad, b.grad = torch.ones(3), torch.ones(2)
    opt.step()
    assert torch.allclose(a.detach(), torch.full((3,), -1e-3)) and torch.allclose(b.detach(), torch.full((2,), -1e-2))
