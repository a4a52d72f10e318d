"""A user's encoder from another package, found through the mute_slam.components entry point."""

from __future__ import annotations

import os
import subprocess
import sys

import yaml

from conftest import REPO


def test_example_plugin_encoder_runs_fit_by_short_name(tmp_path):
    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--target",
         str(site), str(REPO / "examples" / "mute_slam_fourier_encoder")],
        check=True, capture_output=True,
    )
    env = dict(os.environ, PYTHONPATH=str(site))
    run = subprocess.run(
        [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
         "--model.encoder.class_path", "FourierEncoder", "--model.encoder.init_args.n_frequencies", "4",
         "--data.frames", "3", "--data.width", "48", "--data.height", "36", "--data.root", str(tmp_path / "cache"),
         "--model.mapping.first_iters", "2", "--model.tracking.iters", "1",
         "--trainer.logger.init_args.save_dir", str(tmp_path / "runs")],
        env=env, capture_output=True, text=True, cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    run_folder = run.stdout.strip().splitlines()[-1].removeprefix("run folder: ")
    config = yaml.safe_load(open(os.path.join(tmp_path, run_folder, "config.yaml")))
    encoder = config["model"]["encoder"]
    assert encoder["class_path"] == "mute_slam_fourier_encoder.FourierEncoder"
    assert encoder["init_args"]["n_frequencies"] == 4


def test_not_an_encoder_is_rejected_with_a_clear_message(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
         "--model.encoder.class_path", "torch.nn.Linear", "--data.frames", "2", "--data.root", str(tmp_path)],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert run.returncode != 0 and "Encoder" in run.stderr
