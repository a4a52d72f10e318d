"""Every shipped config runs a few frames (on the synthetic scene or a sequence in its own layout)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import REPO
from mute_slam.synthetic.sequence import SequenceSpec, write_sequence

TINY = ["--model.mapping.first_iters", "2", "--model.tracking.iters", "1", "--model.mapping.iters", "1"]
SYNTHETIC_TINY = ["--data.frames", "3", "--data.width", "48", "--data.height", "36"]  # + --data.root (cache)
CONFIGS = sorted(p.relative_to(REPO / "configs").as_posix() for p in (REPO / "configs").rglob("*.yaml"))


def _fit(args, tmp_path):
    run = subprocess.run([sys.executable, "-m", "mute_slam.cli", "fit", *args, *TINY,
                          "--trainer.logger.init_args.save_dir", str(tmp_path / "runs")],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    folder = tmp_path / run.stdout.strip().splitlines()[-1].removeprefix("run folder: ")
    return json.loads((folder / "metrics.json").read_text())


@pytest.mark.parametrize("name", CONFIGS)
def test_config_runs(name, tmp_path):
    if name.startswith("ablations/"):
        args = ["--config", str(REPO / "configs" / "synthetic.yaml"), "--config", str(REPO / "configs" / name),
                *SYNTHETIC_TINY, "--data.root", str(tmp_path / "cache")]
    elif name.startswith("synthetic"):
        args = ["--config", str(REPO / "configs" / name), *SYNTHETIC_TINY, "--data.root", str(tmp_path / "cache")]
    elif name == "replica.yaml":
        sequence = write_sequence(SequenceSpec("room", 3, 48, 36), tmp_path / "replica_room")
        args = ["--config", str(REPO / "configs" / name), "--data.root", str(sequence)]
    else:
        pytest.fail(f"no smoke run defined for configs/{name}")
    metrics = _fit(args, tmp_path)
    assert metrics["frames"] == 3 and "ate_rmse_m" in metrics
