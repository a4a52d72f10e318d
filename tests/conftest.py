"""Shared test helpers: where the real data samples live, one skip helper for data needs, and the Ctrl-C
disposition of the subprocesses that tests interrupt."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


def require_data(name: str) -> Path:
    """Path of a real sample under ../shared/data, or skip with the reason when it is absent."""
    path = SHARED_DATA / name
    if not path.is_dir():
        pytest.skip(f"real data sample {name} not found at {path} (it comes with the shared/ folder)")
    return path


def default_sigint() -> None:
    """``preexec_fn`` of a subprocess a test sends Ctrl-C to: a shell that starts the test run in the background
    (``make test &``) leaves SIGINT ignored, and children would inherit that."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def use_field(scene, field) -> None:
    """Replace ``scene``'s learned field by ``field`` (points -> (tsdf, rgb)) for every query: the whole one
    (mesh extraction) and the renderer's TSDF-only and colour-only ones."""
    scene.field = field
    scene.tsdf = lambda x: field(x)[0]
    scene.color = lambda x: field(x)[1]


def renderer_per_phase(model, frames, read) -> list[tuple[str, int, object]]:
    """Step ``model`` (a MuteSLAM) through ``frames`` and return ``(phase, frame index, read(renderer))`` at
    every render, phase one of ``tracking``, ``mapping``, ``bundle adjustment``."""
    from mute_slam.hooks import SLAMHooks

    phase, seen = [("none", -1)], []

    class Phases(SLAMHooks):
        def on_tracking_start(self, frame):
            phase[0] = ("tracking", frame.index)

        def on_mapping_start(self, frame):
            phase[0] = ("mapping", frame.index)

        def on_bundle_adjustment_start(self, frame):
            phase[0] = ("bundle adjustment", frame.index)

    renderer, forward = model.scene.renderer, model.scene.renderer.forward

    def recording(*args, **kwargs):
        seen.append((*phase[0], read(renderer)))
        return forward(*args, **kwargs)

    renderer.forward = recording
    for frame in frames:
        model.step(frame, Phases())
    return seen
